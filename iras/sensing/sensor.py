"""The 2-D vision module as a :class:`~iras.interfaces.sensor.Sensor` (Sec. IX).

:class:`VisionSensor` locates a part instance with the cell's two cameras and nothing else:
one overhead image (blobs and their world x, y through the two-plane calibration), then,
blob by blob (nearest the hint first, else the blob whose overhead area best fits the
part's model; blobs at the known places of other instances of the model last), one
gripper-camera image straight above the blob (``cell.take_image("gripper", at_xy=...)``),
classified into a model and stable pose class by the exemplars of the cell's models (the
``models`` mapping instance -> model); the first object of the instance's model that is not
where another instance of it is known to lie (``avoid_xy``) gives its pose (x, y of the
centre of mass, theta, as :func:`iras.geometry.placement_transform` takes them). Instances
of one model look the same: which of them is which is the caller's bookkeeping. It never
reads the world state.

When the part is not found it raises :class:`~iras.errors.SensingFailure` with the reason,
most telling first: ``"overlap"`` (a gripper view whose component fits no exemplar and is as
large as a part, shows dark marks the class does not have or lacks its fiducial or holes,
or has another object within a few pixels; the overhead image only hints at it: a blob too
large for one part is still looked at, since the gripper camera resolves gaps the overhead
camera merges), ``"out_of_view"`` (a blob cut by the image border, or a gripper view that
stays cut after re-centring), ``"no_match"`` (a component that matches no exemplar, or
whose corners do not fit its class's outline), ``"unreachable_view"`` (the arm cannot put
the camera above a blob), ``"not_found"``. A model without exemplars raises
:class:`NoExemplars` (an :class:`~iras.errors.UnknownPart`).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from iras.errors import InvalidValue, IrasError, SensingFailure, UnknownPart
from iras.interfaces.sensor import PartDetection
from iras.sensing.calibration import TwoPlaneCalibration
from iras.sensing.exemplars import (
    CALIBRATION_FILE,
    EXEMPLAR_FILE,
    ExemplarSet,
    PoseEstimate,
    classify,
    inner_radius,
    looks_alike,
    pose_fits,
    select_pose,
)
from iras.sensing.gripper import GripperObservation, analyse_gripper_image, segment
from iras.sensing.overhead import Blob, analyse_overhead_image
from iras.sensing.tolerances import (
    AVOID_MARGIN,
    CAMERA_HEIGHT_TOL,
    FIXTURE_RADIUS,
    MAX_CORNER_RMS,
    OVERHEAD_PLANE_Z,
    OVERLAP_AREA_FRACTION,
    RECENTRE_PX,
)

CELL_FILE = Path(__file__).resolve().parents[1] / "data" / "cell.json"
_REASON_RANK = ("overlap", "out_of_view", "no_match", "unreachable_view", "not_found")


@dataclass(frozen=True)
class ComponentResult:
    """What one component of a gripper image was taken for.

    Attributes:
        obs: the pipeline's observation of the component.
        pose_class: the matched class (None: no match).
        part: the matched part.
        d2: squared scaled distance to the nearest exemplar.
        pose: the pose estimate (None: not computed or refused).
        failure: (reason, detail) when the component gave no usable detection.
    """

    obs: GripperObservation
    pose_class: str | None = None
    part: str | None = None
    d2: float = math.inf
    pose: PoseEstimate | None = None
    failure: tuple[str, str] | None = None


@dataclass(frozen=True)
class GripperLook:
    """One gripper-camera image and what its components were taken for.

    Attributes:
        at_xy: where the camera was put (m).
        image: the image (pixels + camera model); None when the arm could not get there.
        results: per component analysed, nearest the image centre first.
        failure: (reason, detail) when there was no image at all.
        ms: processing time (ms), without the cell's time to take the image.
    """

    at_xy: tuple[float, float]
    image: object
    results: tuple[ComponentResult, ...] = ()
    failure: tuple[str, str] | None = None
    ms: float = 0.0


@dataclass
class LocateTrace:
    """Everything one ``locate`` saw, for ``iras vision show`` and the benchmark."""

    overhead_image: object = None
    overhead_threshold: int = 0
    blobs: list[Blob] = field(default_factory=list)
    looks: list[GripperLook] = field(default_factory=list)
    overhead_ms: float = 0.0


class NoExemplars(UnknownPart):
    """A part model the vision module has no exemplars for (run ``iras vision train``).

    Attributes:
        name: the model; instance: the part instance asked for; known: the trained models.
    """

    def __init__(self, model: str, instance: str, known: list[str]):
        self.name, self.instance, self.known = model, instance, sorted(known)
        what = f"part model {model!r}" + (f" (instance {instance!r})" if instance != model else "")
        IrasError.__init__(
            self,
            f"the vision module has no exemplars for {what}; run `iras vision train` "
            f"(trained models: {', '.join(self.known) or 'none'})",
        )


class VisionSensor:
    """Locate parts from images (see the module docstring).

    Args:
        cell: a :class:`~iras.interfaces.cell.CellInterface` whose ``take_image("overhead")``
            and ``take_image("gripper", at_xy=(x, y))`` return
            :class:`~iras.sim.cameras.CameraImage`-like objects (``pixels``, ``camera``).
        exemplars: the trained exemplars (``iras/data/exemplars/exemplars.json`` when None).
        calibration: the overhead calibration (``overhead_calibration.json`` when None).
        fixtures_xy: world x, y of fixtures whose blobs to ignore (cell.json's when None).
        max_looks: at most this many gripper looks per ``locate`` (None: the number of part
            instances + 2, at least 6).
        models: the part instances in the cell, instance -> model (``{"peg_a": "peg2",
            "peg_b": "peg2", "block2": "block2"}``); None: every model with exemplars, each
            its own instance. Components are classified against the classes of these models
            only (``peg`` and ``peg2`` look the same: with both, a peg2 could be taken for a
            peg).

    Attributes:
        instances: instance -> model.
        parts: the instance names, sorted.
        missing_models: models of the cell without exemplars (``locate`` of one of their
            instances raises :class:`NoExemplars`).
        avoid_radius: per model, :func:`~iras.sensing.exemplars.inner_radius` over its
            classes (m): overhead blobs this close to an ``avoid_xy`` point are looked at
            last.
    """

    source = "vision"
    #: ``locate`` takes ``avoid_xy`` (the execution layer asks before passing it).
    accepts_avoid_xy = True

    def __init__(
        self,
        cell,
        exemplars: ExemplarSet | None = None,
        calibration: TwoPlaneCalibration | None = None,
        fixtures_xy: list[tuple[float, float]] | None = None,
        max_looks: int | None = None,
        models: Mapping[str, str] | None = None,
    ):
        self.cell = cell
        try:
            self.exemplars = exemplars or ExemplarSet.load(EXEMPLAR_FILE)
            self.calibration = calibration or TwoPlaneCalibration.load(CALIBRATION_FILE)
        except (OSError, ValueError, KeyError) as exc:
            raise IrasError(
                f"vision exemplars or calibration unusable ({exc}); run `iras vision train`"
            ) from None
        if fixtures_xy is None:
            cell_json = json.loads(CELL_FILE.read_text(encoding="utf-8"))
            fixtures_xy = [
                tuple(f["T_world_fixture"]["xyz"][:2]) for f in cell_json.get("fixtures", [])
            ]
        self.fixtures_xy = [tuple(map(float, xy)) for xy in fixtures_xy]
        trained = self.exemplars.models
        if models is None:
            self.instances = {m: m for m in trained}
        elif isinstance(models, Mapping):
            self.instances = {str(k): str(v) for k, v in models.items()}
        else:
            raise InvalidValue("models", models, "must be a mapping instance -> part model")
        cell_models = sorted(set(self.instances.values()))
        self.missing_models = [m for m in cell_models if m not in trained]
        present = [m for m in cell_models if m in trained]
        self.parts = sorted(self.instances)
        self.max_looks = (
            int(max_looks) if max_looks is not None else max(6, len(self.instances) + 2)
        )
        # The classes each model is classified against: the cell's models' classes, without
        # the classes of other models that look like one of its own (vision cannot tell
        # them apart; the one looked for is the one it takes).
        self.cell_exemplars = self.exemplars.subset(present)
        self.look_alikes: dict[str, dict[str, list[str]]] = {}
        self._classes_for: dict[str, ExemplarSet] = {}
        for m in present:
            own = [e for e in self.cell_exemplars.exemplars if e.part == m]
            alike = {
                a.pose_class: [
                    e.pose_class
                    for e in self.cell_exemplars.exemplars
                    if e.part != m and looks_alike(a, e)
                ]
                for a in own
            }
            self.look_alikes[m] = {k: v for k, v in alike.items() if v}
            drop = {c for v in alike.values() for c in v}
            self._classes_for[m] = self.cell_exemplars.subset(present, drop)
        self.avoid_radius = {
            m: min(inner_radius(e) for e in self.exemplars.exemplars if e.part == m)
            for m in present
        }
        areas = self.cell_exemplars.exemplars or self.exemplars.exemplars
        self.max_part_area = max(e.overhead_area[2] for e in areas)
        self.min_gripper_area = min(e.mean[0] for e in areas)
        self.last_trace: LocateTrace | None = None

    # -- the Sensor protocol ---------------------------------------------------------------

    def locate(
        self,
        part: str,
        hint_xy: tuple[float, float] | None = None,
        avoid_xy: Sequence[tuple[float, float]] = (),
    ) -> PartDetection:
        """Locate the part instance ``part``: an object of its model (see the module
        docstring).

        Args:
            part: the instance (a key of ``models``).
            hint_xy: where to look first (m).
            avoid_xy: table points where other instances of the same model are known to
                lie (m; any point of theirs inside their outline on the table: centre of
                mass, bounding-box centre): an object of the model whose outline holds one
                of them, or passes within :data:`AVOID_MARGIN` of it, is that other instance
                and is not returned.

        Raises:
            UnknownPart: ``part`` is not an instance of the cell.
            NoExemplars: no exemplars for its model (run ``iras vision train``).
            SensingFailure: the part could not be located (reason as above).
        """
        if part not in self.instances:
            raise UnknownPart(part, self.parts)
        model = self.instances[part]
        if model not in self._classes_for:
            raise NoExemplars(model, part, self.exemplars.models)
        avoid = [(float(a[0]), float(a[1])) for a in avoid_xy]
        t_start = time.perf_counter()
        trace = LocateTrace()
        self.last_trace = trace
        blobs = self.overhead(trace)
        reasons: list[tuple[str, str]] = []
        for b in blobs:
            if b.overlap:
                reasons.append(
                    (
                        "overlap",
                        f"overhead blob of {b.area} px at ({b.xy[0]:.3f}, {b.xy[1]:.3f}) is larger than one part",
                    )
                )
            elif b.touches_border:
                reasons.append(
                    (
                        "out_of_view",
                        f"overhead blob at ({b.xy[0]:.3f}, {b.xy[1]:.3f}) is cut by the image border",
                    )
                )
        # Merged (overlap-flagged) blobs are looked at too: the gripper camera resolves
        # parts that the overhead camera cannot tell apart; it decides about overlap.
        candidates = self._order([b for b in blobs if not b.touches_border], model, hint_xy, avoid)
        avoided: list[ComponentResult] = []
        failed: list[tuple[tuple[str, str], tuple[float, float] | None]] = []
        for b in candidates[: self.max_looks]:
            looks = self.look(b.xy, model, trace, avoid=avoid)
            for look in reversed(looks):  # the re-centred look, when there is one, first
                for r in look.results:
                    if r.failure is None and r.part == model:
                        if self._avoided(r, avoid):
                            avoided.append(r)
                        else:
                            return self._detection(part, model, r, b, trace, t_start)
            for look in looks:
                if look.failure is not None:
                    failed.append((look.failure, None))
                failed.extend(
                    (r.failure, _component_xy(look, r)) for r in look.results if r.failure
                )
        if not blobs:
            raise SensingFailure(
                part, "not_found", "the overhead image shows no object on the table"
            )
        # A component refused in one view (seen askew at the view's edge, say) that another
        # view showed to be an instance known elsewhere is no failure.
        outlines = [np.asarray(r.pose.corners_world, dtype=float) for r in avoided]
        reasons.extend(
            f
            for f, xy in failed
            if xy is None or not any(_in_polygon(o, xy, 2 * AVOID_MARGIN) for o in outlines)
        )
        if reasons:
            reasons.sort(key=lambda r: _REASON_RANK.index(r[0]))
            raise SensingFailure(part, reasons[0][0], reasons[0][1])
        if avoided:
            at = ", ".join(sorted({f"({r.pose.xy[0]:.3f}, {r.pose.xy[1]:.3f})" for r in avoided}))
            raise SensingFailure(
                part,
                "not_found",
                f"{len(trace.looks)} view(s) taken; the {model} found (at {at}) "
                "lie where other instances of it are known to be",
            )
        raise SensingFailure(
            part,
            "not_found",
            f"{len(trace.looks)} object(s) looked at, none is a {model} ({part!r})",
        )

    def _avoided(self, r: ComponentResult, avoid: list[tuple[float, float]]) -> bool:
        """The detection's outline (its corners on the table) holds a point of ``avoid``, or
        passes within :data:`AVOID_MARGIN` of it: it is the instance known to lie there."""
        if not avoid or r.pose is None:
            return False
        poly = np.asarray(r.pose.corners_world, dtype=float)
        return any(_in_polygon(poly, a, AVOID_MARGIN) for a in avoid)

    # -- the two pipelines on the cell's images ---------------------------------------------

    def overhead(self, trace: LocateTrace | None = None) -> list[Blob]:
        """Take and analyse an overhead image; blobs of fixtures are left out."""
        img = self.cell.take_image("overhead")
        t0 = time.perf_counter()
        thr, blobs = analyse_overhead_image(
            np.asarray(img.pixels), self.calibration, self.max_part_area
        )
        blobs = [
            b for b in blobs if all(math.dist(b.xy, f) > FIXTURE_RADIUS for f in self.fixtures_xy)
        ]
        ms = (time.perf_counter() - t0) * 1e3
        if trace is not None:
            trace.overhead_image, trace.overhead_threshold, trace.blobs, trace.overhead_ms = (
                img,
                thr,
                blobs,
                ms,
            )
        return blobs

    def look(
        self,
        xy: tuple[float, float],
        want: str | None = None,
        trace: LocateTrace | None = None,
        recentre: bool = True,
        avoid: Sequence[tuple[float, float]] = (),
    ) -> list[GripperLook]:
        """Put the gripper camera above ``xy`` and analyse its image: the components fully
        in view, nearest the image centre first, until one is an object of model ``want``
        (all when None) whose outline holds no point of ``avoid`` (see :meth:`locate`).
        Components are classified against the cell's models (for ``want``, without the
        classes of other models that look like its own). When ``want`` was found far from
        the image centre, or not found while a component was cut by the border or refused
        far from the centre, the camera is put straight above that component once more.

        Returns:
            the looks taken (one, or two after re-centring).
        """
        try:
            img = self.cell.take_image("gripper", at_xy=(float(xy[0]), float(xy[1])))
        except IrasError as exc:
            look = GripperLook(tuple(xy), None, failure=("unreachable_view", str(exc)))
            if trace is not None:
                trace.looks.append(look)
            return [look]
        t0 = time.perf_counter()
        cam_z = float(img.camera.T_world_camera[2, 3])
        if abs(cam_z - self.exemplars.camera_height) > CAMERA_HEIGHT_TOL:
            look = GripperLook(
                tuple(xy),
                img,
                failure=(
                    "no_match",
                    (
                        f"the gripper camera is {cam_z:.3f} m above the table; the exemplars were trained "
                        f"at {self.exemplars.camera_height:.3f} m (run `iras vision train`)"
                    ),
                ),
            )
            if trace is not None:
                trace.looks.append(look)
            return [look]
        classes = self._classes_for.get(want, self.cell_exemplars) if want else self.cell_exemplars
        if not classes.exemplars:
            classes = self.exemplars
        pixels = np.asarray(img.pixels)
        seg = segment(pixels)
        H, W = pixels.shape
        comps = sorted(
            seg.components, key=lambda c: math.hypot(c.centroid[0] - W / 2, c.centroid[1] - H / 2)
        )
        results, cut = [], []
        for comp in comps:
            if comp.touches_border:
                cut.append(comp)
                results.append(
                    ComponentResult(
                        GripperObservation(seg.threshold, comp),
                        failure=(
                            "out_of_view",
                            f"an object in the gripper camera's view at ({xy[0]:.3f}, {xy[1]:.3f}) is cut by the image border",
                        ),
                    )
                )
                continue
            obs = analyse_gripper_image(pixels, seg, comp)
            r = self._judge(tuple(xy), img, obs, classes)
            results.append(r)
            if (
                want is not None
                and r.failure is None
                and r.part == want
                and not self._avoided(r, avoid)
            ):
                break
        if not comps:
            results.append(
                ComponentResult(
                    GripperObservation(seg.threshold, None),
                    failure=(
                        "not_found",
                        f"nothing in the gripper camera's view at ({xy[0]:.3f}, {xy[1]:.3f})",
                    ),
                )
            )
        look = GripperLook(tuple(xy), img, tuple(results), ms=(time.perf_counter() - t0) * 1e3)
        if trace is not None:
            trace.looks.append(look)
        if want is None or not recentre:
            return [look]
        # Look again from straight above a component far from the image centre: the part
        # asked for (for a view like the training views), or else the nearest component
        # that was cut by the border or refused (it may be the part, seen askew).
        cx, cy = W / 2, H / 2
        found = [
            r
            for r in results
            if r.failure is None and r.part == want and not self._avoided(r, avoid)
        ]
        pool = found or [
            r for r in results if r.failure is not None and r.obs.component is not None
        ]
        far = [
            r
            for r in pool
            if math.hypot(r.obs.component.centroid[0] - cx, r.obs.component.centroid[1] - cy)
            > RECENTRE_PX
        ]
        if not far or (found and len(far) < len(found)):
            return [look]
        u, v = far[0].obs.component.centroid
        new_xy = tuple(
            float(c) for c in img.camera.backproject_to_plane(np.array([[u, v]]), 0.03)[0, :2]
        )
        return [look, *self.look(new_xy, want, trace, recentre=False, avoid=avoid)]

    def _judge(self, xy, img, obs: GripperObservation, classes: ExemplarSet) -> ComponentResult:
        ex, d2, ranking = classify(obs.features, classes)
        if obs.crowded:
            return ComponentResult(
                obs,
                d2=d2,
                failure=(
                    "overlap",
                    f"at ({xy[0]:.3f}, {xy[1]:.3f}): another object touches this one, too close to measure its outline",
                ),
            )
        if ex is None:
            big = obs.area >= OVERLAP_AREA_FRACTION * self.min_gripper_area
            reason = "overlap" if (big or obs.n_fiducials > 1) else "no_match"
            why = f"features {np.round(obs.features, 1).tolist()} match no exemplar (nearest {ranking[0][0]}, d2 = {d2:.1f})"
            if obs.n_fiducials > 1:
                why += f"; {obs.n_fiducials} dark marks near its corners"
            return ComponentResult(
                obs, d2=d2, failure=(reason, f"at ({xy[0]:.3f}, {xy[1]:.3f}): {why}")
            )
        at = f"at ({xy[0]:.3f}, {xy[1]:.3f})"
        fits = pose_fits(obs, img.camera, ex)
        if not fits:
            return ComponentResult(
                obs,
                ex.pose_class,
                ex.part,
                d2,
                None,
                ("no_match", f"{ex.pose_class}: no outline template with {obs.n_corners} corners"),
            )
        pose = select_pose(fits)
        if pose is None:
            closest = min(fits, key=lambda f: f.rms)
            if closest.rms > MAX_CORNER_RMS:
                failure = (
                    "no_match",
                    f"{ex.pose_class}: corners off its outline by {closest.rms * 1000:.2f} mm RMS",
                )
            else:
                # Every stable pose shows a fiducial from above: something covers it.
                failure = (
                    "overlap",
                    f"{at}: looks like {ex.pose_class} but shows no fiducial mark where the class has it (covered by another part?)",
                )
            return ComponentResult(obs, ex.pose_class, ex.part, d2, None, failure)
        t = next(t for t in ex.templates if t.face == pose.face)
        if pose.marks_unexplained:
            return ComponentResult(
                obs,
                ex.pose_class,
                ex.part,
                d2,
                None,
                (
                    "overlap",
                    f"{at}: looks like {ex.pose_class} but shows {len(obs.marks_uv)} dark marks where one part shows {1 + len(t.holes_xy)} (another part on it?)",
                ),
            )
        if pose.holes_missing:
            return ComponentResult(
                obs,
                ex.pose_class,
                ex.part,
                d2,
                None,
                (
                    "overlap",
                    f"{at}: looks like {ex.pose_class} but {pose.holes_missing} of its {len(t.holes_xy)} holes are not seen (covered by another part?)",
                ),
            )
        if pose.rms > MAX_CORNER_RMS:
            return ComponentResult(
                obs,
                ex.pose_class,
                ex.part,
                d2,
                pose,
                (
                    "no_match",
                    f"{ex.pose_class}: corners off its outline by {pose.rms * 1000:.2f} mm RMS",
                ),
            )
        return ComponentResult(obs, ex.pose_class, ex.part, d2, pose)

    def _detection(
        self,
        part: str,
        model: str,
        r: ComponentResult,
        b: Blob,
        trace: LocateTrace,
        t_start: float,
    ) -> PartDetection:
        pose = r.pose
        gripper_ms = sum(lk.ms for lk in trace.looks)
        return PartDetection(
            part,
            r.pose_class,
            float(pose.xy[0]),
            float(pose.xy[1]),
            float(pose.theta),
            source=self.source,
            ms=trace.overhead_ms + gripper_ms,
            info={
                "model": model,
                "overhead_ms": trace.overhead_ms,
                "gripper_ms": gripper_ms,
                "looks": len(trace.looks),
                "face": pose.face,
                "theta_period": self.exemplars.by_class(r.pose_class).theta_period,
                "xy_ambiguity_m": self.exemplars.by_class(r.pose_class).xy_ambiguity,
                "corner_rms_m": pose.rms,
                "fiducial_error_m": pose.fiducial_error,
                "theta_all_edges": pose.theta_all_edges,
                "d2": r.d2,
                "features": r.obs.features.tolist(),
                "blob_xy": list(b.xy),
                "look_alikes": self.look_alikes.get(model, {}).get(r.pose_class, []),
                "wall_ms": (time.perf_counter() - t_start) * 1e3,
            },
        )

    def _order(self, blobs: list[Blob], model: str, hint_xy, avoid=()) -> list[Blob]:
        """Blobs nearest the hint first, else best fitting the model's overhead areas; those
        at an ``avoid`` point last."""
        if hint_xy is not None:
            out = sorted(blobs, key=lambda b: math.dist(b.xy, hint_xy))
        else:
            areas = [e.overhead_area[1] for e in self.exemplars.exemplars if e.part == model]

            def misfit(b: Blob) -> float:
                return min(abs(math.log(b.area / a)) for a in areas)

            out = sorted(blobs, key=misfit)
        if avoid:
            rad = self.avoid_radius[model]
            out.sort(key=lambda b: any(math.dist(b.xy, a) < rad for a in avoid))
        return out


def _in_polygon(poly: np.ndarray, pt: tuple[float, float], margin: float = 0.0) -> bool:
    """``pt`` inside the closed polygon ``poly`` ``(n, 2)`` (even-odd rule), or within
    ``margin`` of its boundary."""
    x, y = float(pt[0]), float(pt[1])
    P, Q = poly, np.roll(poly, -1, axis=0)
    E = Q - P
    t = np.clip(
        ((x - P[:, 0]) * E[:, 0] + (y - P[:, 1]) * E[:, 1])
        / np.maximum(np.sum(E * E, axis=1), 1e-18),
        0.0,
        1.0,
    )
    if np.hypot(P[:, 0] + t * E[:, 0] - x, P[:, 1] + t * E[:, 1] - y).min() <= margin:
        return True
    crosses = (P[:, 1] > y) != (Q[:, 1] > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_at = P[:, 0] + (y - P[:, 1]) * E[:, 0] / E[:, 1]
    return bool(np.count_nonzero(crosses & (x < x_at)) % 2)


def _component_xy(look: GripperLook, r: ComponentResult) -> tuple[float, float] | None:
    """Table x, y under a component's centroid in ``look``'s image (None without one)."""
    if look.image is None or r.obs.component is None:
        return None
    uv = np.array([r.obs.component.centroid], dtype=float)
    xy = look.image.camera.backproject_to_plane(uv, OVERHEAD_PLANE_Z)[0, :2]
    return float(xy[0]), float(xy[1])
