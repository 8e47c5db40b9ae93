"""The 2-D vision module as a :class:`~iras.interfaces.sensor.Sensor` (Sec. IX).

:class:`VisionSensor` locates a part instance with the cell's two cameras and nothing else:
one overhead image (blobs and their world x, y through the two-plane calibration), then,
blob by blob (nearest the hint first, else the blob whose overhead area best fits the
part's model; blobs at the known places of other instances of the model last), one
gripper-camera image straight above the blob (``cell.take_image("gripper", at_xy=...)``)
and, while the parts in it stay merged or cut by the image border, more from other points
of it (beside a neighbour already measured, along its principal axis; at most ``max_looks``
images per ``locate``), each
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
large for one part is looked at, since the gripper camera resolves gaps the overhead camera
merges, and is reported only when its views do not resolve it), ``"out_of_view"`` (a blob
cut by the image border, or a gripper view that stays cut after re-centring),
``"no_match"`` (a component that matches no exemplar, or whose corners do not fit its
class's outline), ``"unreachable_view"`` (the arm cannot put the camera above a blob, or
the gripper image is blocked: mostly darker than the table, as with a part held in the
gripper), ``"not_found"``. A model without exemplars raises
:class:`NoExemplars` (an :class:`~iras.errors.UnknownPart`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from iras.errors import InvalidValue, IrasError, SensingFailure, UnknownPart
from iras.geometry.cell import load_cell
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
    ALIKE_RMS_MARGIN,
    AVOID_MARGIN,
    AXIS_VIEW_FRACTIONS,
    BESIDE_VIEW_INSETS,
    BLOCKED_FRACTION,
    BLOCKED_GREY,
    CAMERA_HEIGHT_TOL,
    FIXTURE_RADIUS,
    MATCH_D2,
    MAX_CORNER_RMS,
    MERGED_EXPLAINED_FRACTION,
    MISFIT_OVERLAP_RMS,
    OVERHEAD_PLANE_Z,
    OVERLAP_AREA_FRACTION,
    RECENTRE_PX,
    VIEW_SPACING,
)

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
        merged: the component may be several objects side by side (another object within
            :data:`~iras.sensing.tolerances.NEAR_PX` of it, or it matches no exemplar and
            is as large as a part), or it is cut by the image border: another view may show
            it whole and apart.
    """

    obs: GripperObservation
    pose_class: str | None = None
    part: str | None = None
    d2: float = math.inf
    pose: PoseEstimate | None = None
    failure: tuple[str, str] | None = None
    merged: bool = False
    alternatives: tuple[tuple[str, PoseEstimate], ...] = ()


@dataclass(frozen=True)
class GripperLook:
    """One gripper-camera image and what its components were taken for.

    Attributes:
        at_xy: where the camera was put (m).
        image: the image (pixels + camera model); None when the arm could not get there.
        results: per component analysed, nearest the image centre first.
        failure: (reason, detail) when there was no image at all, or none to analyse.
        ms: processing time (ms), without the cell's time to take the image.
        blocked: the image does not see the table (something right in front of the camera).
    """

    at_xy: tuple[float, float]
    image: object
    results: tuple[ComponentResult, ...] = ()
    failure: tuple[str, str] | None = None
    ms: float = 0.0
    blocked: bool = False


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
    #: ``locate`` looks with the gripper camera: a part held in the gripper blocks its view
    #: (the execution layer sets a held part down before it asks, where it can).
    uses_gripper_camera = True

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
            fixtures_xy = [
                (float(f.T_world_fixture[0, 3]), float(f.T_world_fixture[1, 3]))
                for f in load_cell().fixtures.values()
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
        if not blobs:
            raise SensingFailure(
                part, "not_found", "the overhead image shows no object on the table"
            )
        reasons: list[tuple[str, str]] = [
            (
                "out_of_view",
                f"overhead blob at ({b.xy[0]:.3f}, {b.xy[1]:.3f}) is cut by the image border",
            )
            for b in blobs
            if b.touches_border
        ]
        # Blobs too large for one part are looked at like the others: the gripper camera
        # resolves parts that the overhead camera cannot tell apart, and decides about
        # overlap. At most max_looks gripper images in all.
        candidates = self._order([b for b in blobs if not b.touches_border], model, hint_xy, avoid)
        visited: list[tuple[Blob, list[GripperLook]]] = []
        unvisited: list[Blob] = []
        for b in candidates:
            if len(trace.looks) >= self.max_looks:
                unvisited.append(b)
                continue
            hit, looks = self._search_blob(b, blobs, model, trace, hint_xy, avoid)
            if hit is not None:
                return self._detection(part, model, hit, b, trace, t_start)
            visited.append((b, looks))
            blocked = next((lk for lk in looks if lk.blocked), None)
            if blocked is not None:
                # Every view would be: the camera itself cannot see (a part is held).
                raise SensingFailure(part, blocked.failure[0], blocked.failure[1])
        # A component refused in one view (seen askew at the view's edge, merged with a
        # neighbour) that another view measured cleanly is no failure.
        measured = _measured(trace.looks)
        overhead_reasons: list[tuple[str, str]] = []
        for b, looks in visited:
            failed = _unexplained(looks, measured)
            reasons.extend(failed)
            if b.overlap and (failed or len(_own(_measured(looks), b, blobs)) < 2):
                overhead_reasons.append(_blob_overlap(b, len(looks)))
        overhead_reasons.extend(_blob_overlap(b, 0) for b in unvisited if b.overlap)
        reasons.extend(overhead_reasons)
        if reasons:
            reasons.sort(key=lambda r: _REASON_RANK.index(r[0]))
            raise SensingFailure(part, reasons[0][0], reasons[0][1])
        avoided = [
            r
            for lk in trace.looks
            for r in lk.results
            if r.failure is None and r.part == model and self._avoided(r, avoid)
        ]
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

    def _search_blob(
        self,
        b: Blob,
        blobs: list[Blob],
        model: str,
        trace: LocateTrace,
        hint_xy,
        avoid: list[tuple[float, float]],
    ) -> tuple[ComponentResult | None, list[GripperLook]]:
        """Look for an object of ``model`` in overhead blob ``b``: from above its centroid
        (re-centred on a component far from the image centre, see :meth:`look`), then,
        while the views show components of this blob (nearer its principal axis than any
        other blob's) merged or cut by the image border, or while the blob is too large for
        one part and fewer than two objects of it were measured, from other points of the
        blob as long as the budget of ``max_looks`` images lasts: just inside the rest of
        the blob beside a neighbour that a view measured (:meth:`_beside_views`), else
        points of its principal axis towards either end (:data:`AXIS_VIEW_FRACTIONS`).

        Returns:
            the first clean component of ``model`` whose outline holds no ``avoid`` point
            (None: not found), and the looks taken.
        """
        looks = self.look(
            b.xy, model, trace, avoid=avoid, max_images=self.max_looks - len(trace.looks)
        )
        hit = self._wanted(looks, model, avoid)
        if hit is not None or any(lk.blocked for lk in looks):
            return hit, looks
        axis = self._axis_views(b, hint_xy, avoid)
        while self.max_looks > len(trace.looks):
            measured = _measured(looks)
            own = _own(measured, b, blobs)
            # A blob too large for one part holds two objects at least.
            if not (_merged_or_cut(looks, measured, b, blobs) or (b.overlap and len(own) < 2)):
                break
            pending = [
                xy
                for xy in self._beside_views(b, [_outline(m) for m in own]) + axis
                if all(math.dist(xy, lk.at_xy) >= VIEW_SPACING for lk in looks)
            ]
            if not pending:
                break
            xy = pending[0]
            if xy in axis:
                axis.remove(xy)
            more = self.look(
                xy, model, trace, avoid=avoid, max_images=self.max_looks - len(trace.looks)
            )
            looks.extend(more)
            hit = self._wanted(more, model, avoid)
            if hit is not None or any(lk.blocked for lk in more):
                return hit, looks
        return None, looks

    def _beside_views(self, b: Blob, outlines: list[np.ndarray]) -> list[tuple[float, float]]:
        """For each object measured in the blob whose outline does not hold the blob's
        centroid (a neighbour of what dominates the blob): the point of its outline nearest
        the centroid, moved :data:`BESIDE_VIEW_INSETS` on towards the centroid. From there
        the camera sees the gap between the neighbour and the rest of the blob nearly
        straight down: a tall part's top edges, seen from above its middle, hang over a
        neighbour a few millimetres away (parallax); seen from just inside its edge, they
        do not."""
        c = np.asarray(b.xy, dtype=float)
        out = []
        for inset in BESIDE_VIEW_INSETS:
            for o in outlines:
                if _in_polygon(o, b.xy):
                    continue
                q = _nearest_on_polygon(o, c)
                d = c - q
                n = float(np.linalg.norm(d))
                if n < 1e-9:
                    continue
                p = q + d / n * min(inset, n)
                out.append((float(p[0]), float(p[1])))
        return out

    def _axis_views(self, b: Blob, hint_xy, avoid) -> list[tuple[float, float]]:
        """View points along ``b``'s principal axis, nearest the centroid first; of each
        pair, first the end nearer the hint, else the end farther from the known
        instances (``avoid``)."""
        out = []
        for f in AXIS_VIEW_FRACTIONS:
            pair = [b.along_axis(f), b.along_axis(-f)]
            if hint_xy is not None:
                pair.sort(key=lambda p: math.dist(p, hint_xy))
            elif avoid:
                pair.sort(key=lambda p: -min(math.dist(p, a) for a in avoid))
            out.extend(pair)
        return out

    def _wanted(
        self, looks: list[GripperLook], model: str, avoid: list[tuple[float, float]]
    ) -> ComponentResult | None:
        """The first clean component of ``model`` not at an ``avoid`` point, the latest
        look (the re-centred one, when there is one) first."""
        for look in reversed(looks):
            for r in look.results:
                if r.failure is None and r.part == model and not self._avoided(r, avoid):
                    return r
        return None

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
        max_images: int | None = None,
    ) -> list[GripperLook]:
        """Put the gripper camera above ``xy`` and analyse its image: the components fully
        in view, nearest the image centre first, until one is an object of model ``want``
        (all when None) whose outline holds no point of ``avoid`` (see :meth:`locate`).
        Components are classified against the cell's models (for ``want``, without the
        classes of other models that look like its own). When ``want`` was found far from
        the image centre, or not found while a component was cut by the border or refused
        far from the centre, the camera is put straight above that component once more
        (unless ``max_images`` < 2). An image mostly darker than the table can be (something
        right in front of the camera: a part held in the gripper) is not analysed: its look
        is ``blocked`` (reason ``"unreachable_view"``).

        Returns:
            the looks taken (one, or two after re-centring).
        """
        if max_images is not None and max_images < 2:
            recentre = False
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
        pixels = np.asarray(img.pixels)
        dark = float(np.mean(pixels[::4, ::4] < BLOCKED_GREY))
        if dark > BLOCKED_FRACTION:
            look = GripperLook(
                tuple(xy),
                img,
                failure=(
                    "unreachable_view",
                    f"the gripper camera's view at ({xy[0]:.3f}, {xy[1]:.3f}) is blocked: "
                    f"{dark:.0%} of its image is darker than the table (a part held in the gripper?)",
                ),
                ms=(time.perf_counter() - t0) * 1e3,
                blocked=True,
            )
            if trace is not None:
                trace.looks.append(look)
            return [look]
        classes = self._classes_for.get(want, self.cell_exemplars) if want else self.cell_exemplars
        if not classes.exemplars:
            classes = self.exemplars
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
                        merged=True,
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
        # that was cut by the border or refused (it may be the part, seen askew), unless a
        # view measured it already or was taken from there.
        cx, cy = W / 2, H / 2
        found = [
            r
            for r in results
            if r.failure is None and r.part == want and not self._avoided(r, avoid)
        ]
        earlier = trace.looks if trace is not None else [look]
        measured = _measured(earlier)
        pool = found or [
            r
            for r in results
            if r.failure is not None
            and r.obs.component is not None
            and not _explained(look, r, measured)
        ]
        far = [
            r
            for r in pool
            if math.hypot(r.obs.component.centroid[0] - cx, r.obs.component.centroid[1] - cy)
            > RECENTRE_PX
        ]
        if not far or (found and len(far) < len(found)):
            return [look]
        for r in far:
            u, v = r.obs.component.centroid
            new_xy = tuple(
                float(c) for c in img.camera.backproject_to_plane(np.array([[u, v]]), 0.03)[0, :2]
            )
            if all(math.dist(new_xy, lk.at_xy) >= VIEW_SPACING for lk in earlier):
                return [look, *self.look(new_xy, want, trace, recentre=False, avoid=avoid)]
        return [look]

    def _judge(self, xy, img, obs: GripperObservation, classes: ExemplarSet) -> ComponentResult:
        """The component as a class of ``classes``: the nearest exemplar by the features;
        where other classes of the same model are within :data:`MATCH_D2` too (they look
        alike, :func:`~iras.sensing.exemplars.alike_classes`), the outline decides: each
        such class's templates are fitted and the smallest corner residual wins. Classes
        whose outline fits within :data:`ALIKE_RMS_MARGIN` of the winner's stay as the
        result's ``alternatives``: vision cannot tell them apart, execution must."""
        ex, d2, ranking = classify(obs.features, classes)
        first = self._judge_as(xy, img, obs, ex, d2, ranking)
        if ex is None or first.merged or obs.crowded:
            return first
        rivals = [
            (c, dd)
            for c, dd in ranking[1:]
            if dd <= MATCH_D2 and classes.by_class(c).part == ex.part
        ]
        if not rivals:
            return first
        results = [first] + [
            self._judge_as(xy, img, obs, classes.by_class(c), dd, ranking) for c, dd in rivals
        ]
        ok = [r for r in results if r.failure is None and r.pose is not None]
        if not ok:
            return first
        ok.sort(key=lambda r: r.pose.rms)
        best = ok[0]
        alts = tuple(
            (r.pose_class, r.pose) for r in ok[1:] if r.pose.rms <= best.pose.rms + ALIKE_RMS_MARGIN
        )
        return replace(best, alternatives=alts)

    def _judge_as(
        self, xy, img, obs: GripperObservation, ex, d2: float, ranking
    ) -> ComponentResult:
        """The component taken for class ``ex`` (None: no class near enough)."""
        if obs.crowded:
            return ComponentResult(
                obs,
                d2=d2,
                failure=(
                    "overlap",
                    f"at ({xy[0]:.3f}, {xy[1]:.3f}): another object touches this one, too close to measure its outline",
                ),
                merged=True,
            )
        if ex is None:
            big = obs.area >= OVERLAP_AREA_FRACTION * self.min_gripper_area
            reason = "overlap" if (big or obs.n_fiducials > 1) else "no_match"
            why = f"features {np.round(obs.features, 1).tolist()} match no exemplar (nearest {ranking[0][0]}, d2 = {d2:.1f})"
            if obs.n_fiducials > 1:
                why += f"; {obs.n_fiducials} dark marks near its corners"
            return ComponentResult(
                obs, d2=d2, failure=(reason, f"at ({xy[0]:.3f}, {xy[1]:.3f}): {why}"), merged=big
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
                return self._misfit(obs, ex, d2, None, closest.rms, at)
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
            return self._misfit(obs, ex, d2, pose, pose.rms, at)
        return ComponentResult(obs, ex.pose_class, ex.part, d2, pose)

    def _misfit(self, obs, ex, d2, pose, rms: float, at: str) -> ComponentResult:
        """A component classified as ``ex`` whose corners do not fit its outline: no match;
        overlap when they are far off (:data:`MISFIT_OVERLAP_RMS`) and the component is as
        large as a part (several parts whose joint features happen to resemble a class)."""
        why = f"{ex.pose_class}: corners off its outline by {rms * 1000:.2f} mm RMS"
        if rms > MISFIT_OVERLAP_RMS and obs.area >= OVERLAP_AREA_FRACTION * self.min_gripper_area:
            return ComponentResult(
                obs,
                ex.pose_class,
                ex.part,
                d2,
                pose,
                ("overlap", f"{at}: looks like {why} (several parts?)"),
                merged=True,
            )
        return ComponentResult(obs, ex.pose_class, ex.part, d2, pose, ("no_match", why))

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
                # other classes of the model this component fits as well (execution resolves)
                "alternatives": [
                    {
                        "pose_class": c,
                        "x": float(p.xy[0]),
                        "y": float(p.xy[1]),
                        "theta": float(p.theta),
                        "corner_rms_m": float(p.rms),
                    }
                    for c, p in r.alternatives
                ],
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


def _nearest_on_polygon(poly: np.ndarray, pt: np.ndarray) -> np.ndarray:
    """The point of the closed polygon ``poly`` ``(n, 2)``'s boundary nearest ``pt``."""
    P, Q = poly, np.roll(poly, -1, axis=0)
    E = Q - P
    t = np.clip(np.sum((pt - P) * E, axis=1) / np.maximum(np.sum(E * E, axis=1), 1e-18), 0, 1)
    X = P + t[:, None] * E
    return X[int(np.argmin(np.hypot(*(X - pt).T)))]


def _component_xy(look: GripperLook, r: ComponentResult) -> tuple[float, float] | None:
    """Table x, y under a component's centroid in ``look``'s image (None without one)."""
    if look.image is None or r.obs.component is None:
        return None
    uv = np.array([r.obs.component.centroid], dtype=float)
    xy = look.image.camera.backproject_to_plane(uv, OVERHEAD_PLANE_Z)[0, :2]
    return float(xy[0]), float(xy[1])


def _outline(r: ComponentResult) -> np.ndarray:
    """The table outline ``(n, 2)`` of a measured component (its corners on the table)."""
    return np.asarray(r.pose.corners_world, dtype=float)


def _measured(looks: Sequence[GripperLook], tol: float = 0.005) -> list[ComponentResult]:
    """The components measured cleanly in ``looks``, whatever their model, one per object
    (the same object in several views: outline centroids within ``tol``, m)."""
    out: list[ComponentResult] = []
    for lk in looks:
        for r in lk.results:
            if r.failure is not None or r.pose is None:
                continue
            c = _outline(r).mean(axis=0)
            if all(np.linalg.norm(c - _outline(m).mean(axis=0)) > tol for m in out):
                out.append(r)
    return out


def _own(measured: list[ComponentResult], b: Blob, blobs: Sequence[Blob]) -> list[ComponentResult]:
    """The objects of ``measured`` that belong to blob ``b``."""
    return [m for m in measured if _nearest_blob(blobs, _outline(m).mean(axis=0)) is b]


def _explained(lk: GripperLook, r: ComponentResult, measured: list[ComponentResult]) -> bool:
    """A refused component of ``lk`` is explained by objects other views measured cleanly:
    a component refused as merged by the objects whose outline centres fall inside its
    contour, when their areas make up :data:`MERGED_EXPLAINED_FRACTION` of its own (the
    image scale of a face depends on its height only); any other by an object whose
    outline holds the component's table point."""
    xy = _component_xy(lk, r)
    if xy is None or not measured:
        return False
    contour = r.obs.contour
    if r.merged and len(contour) >= 3:
        c = np.array([_outline(m).mean(axis=0) for m in measured])
        uv, z = lk.image.camera.project(np.column_stack([c, np.full(len(c), OVERHEAD_PLANE_Z)]))
        inside = [
            m
            for m, p, d in zip(measured, uv, z, strict=True)
            if d > 0 and _in_polygon(contour, (float(p[0]), float(p[1])))
        ]
        return sum(m.obs.area for m in inside) >= MERGED_EXPLAINED_FRACTION * r.obs.area
    return any(_in_polygon(_outline(m), xy, 2 * AVOID_MARGIN) for m in measured)


def _failures(
    looks: Sequence[GripperLook], measured: list[ComponentResult]
) -> list[tuple[tuple[str, str], ComponentResult | None]]:
    """The failures of ``looks`` (with their component's result; None for a look without
    one) that the objects other views measured do not explain (:func:`_explained`)."""
    out: list[tuple[tuple[str, str], ComponentResult | None]] = []
    for lk in looks:
        if lk.failure is not None:
            out.append((lk.failure, None))
        for r in lk.results:
            if r.failure is not None and not _explained(lk, r, measured):
                out.append((r.failure, r))
    return out


def _unexplained(
    looks: Sequence[GripperLook], measured: list[ComponentResult]
) -> list[tuple[str, str]]:
    return [f for f, _ in _failures(looks, measured)]


def _merged_or_cut(
    looks: Sequence[GripperLook],
    measured: list[ComponentResult],
    b: Blob,
    blobs: Sequence[Blob],
) -> bool:
    """A component of ``looks`` that belongs to blob ``b`` (its table point is nearer
    ``b``'s principal axis than any other blob's) was refused as possibly merged with
    others or cut by the image border (``ComponentResult.merged``), and the objects
    measured do not explain it."""
    for lk in looks:
        for r in lk.results:
            if not r.merged or _explained(lk, r, measured):
                continue
            xy = _component_xy(lk, r)
            if xy is not None and _nearest_blob(blobs, xy) is b:
                return True
    return False


def _nearest_blob(blobs: Sequence[Blob], xy) -> Blob:
    """The blob whose principal axis passes nearest the table point ``xy``."""
    return min(blobs, key=lambda o: _axis_distance(o, (float(xy[0]), float(xy[1]))))


def _axis_distance(b: Blob, xy: tuple[float, float]) -> float:
    """Distance (m) from ``xy`` to the segment between the ends of ``b``'s principal axis."""
    p = np.asarray(xy, dtype=float)
    a, e = (np.asarray(v, dtype=float) for v in (b.ends_xy or (b.xy, b.xy)))
    d = e - a
    t = float(np.clip(np.dot(p - a, d) / max(float(np.dot(d, d)), 1e-18), 0.0, 1.0))
    return float(np.linalg.norm(a + t * d - p))


def _blob_overlap(b: Blob, views: int) -> tuple[str, str]:
    seen = (
        f"; {views} gripper view(s) did not resolve it"
        if views
        else "; not looked at (look budget spent)"
    )
    return (
        "overlap",
        f"overhead blob of {b.area} px at ({b.xy[0]:.3f}, {b.xy[1]:.3f}) is larger than one part{seen}",
    )
