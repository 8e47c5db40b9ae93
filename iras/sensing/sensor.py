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

Over 600 lines: :class:`VisionSensor` is one search over looks (overhead blobs, gripper looks,
re-centring, judging, bounds) whose steps share the sensor's state; the pure pieces already
live in :mod:`~iras.sensing.looks`, :mod:`~iras.sensing.judging` and :mod:`~iras.sensing.bounds`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence

import numpy as np

from iras.errors import InvalidValue, IrasError, SensingFailure, UnknownPart
from iras.geometry.cell import CellModel, load_cell
from iras.interfaces.noise import NoiseSpec
from iras.interfaces.sensor import PartDetection
from iras.sensing.bounds import vision_bounds
from iras.sensing.calibration import TwoPlaneCalibration
from iras.sensing.exemplars import (
    CALIBRATION_FILE,
    EXEMPLAR_FILE,
    ExemplarSet,
    inner_radius,
    looks_alike,
)
from iras.sensing.gripper import GripperObservation, analyse_gripper_image, segment
from iras.sensing.judging import ComponentResult, judge
from iras.sensing.looks import (
    GripperLook,
    LocateTrace,
    axis_views,
    beside_views,
    blob_overlap,
    is_avoided,
    is_explained,
    measured_objects,
    merged_or_cut,
    objects_of_blob,
    order_blobs,
    outline,
    unexplained_failures,
    wanted_component,
)
from iras.sensing.overhead import Blob, analyse_overhead_image
from iras.sensing.tolerances import (
    BLOCKED_FRACTION,
    BLOCKED_GREY,
    CAMERA_HEIGHT_TOL,
    FIXTURE_RADIUS,
    RECENTRE_PX,
    VIEW_SPACING,
)

_REASON_RANK = ("overlap", "out_of_view", "no_match", "unreachable_view", "not_found")


def fixture_points(cell_model: CellModel) -> list[tuple[float, float]]:
    """World x, y (m) of the cell's fixtures: the overhead blobs there are not parts."""
    return [
        (float(f.T_world_fixture[0, 3]), float(f.T_world_fixture[1, 3]))
        for f in cell_model.fixtures.values()
    ]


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
        fixtures_xy: world x, y of fixtures whose blobs to ignore (:func:`fixture_points` of
            the cell in force when None).
        max_looks: at most this many gripper looks per ``locate`` (None: the number of part
            instances + 2, at least 6).
        models: the part instances in the cell, instance -> model (``{"peg_a": "peg2",
            "peg_b": "peg2", "block2": "block2"}``); None: every model with exemplars, each
            its own instance. Components are classified against the classes of these models
            only (``peg`` and ``peg2`` look the same: with both, a peg2 could be taken for a
            peg).
        noise: the cell's declared accuracy (:class:`~iras.interfaces.noise.NoiseSpec`; none
            when None): its gripper-camera calibration bounds enter the detections' ``bounds``
            (:mod:`iras.sensing.bounds`).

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
        noise: NoiseSpec | None = None,
    ):
        self.cell = cell
        self.noise = noise if noise is not None else NoiseSpec()
        if not isinstance(self.noise, NoiseSpec):
            raise InvalidValue("noise", noise, "must be a NoiseSpec")
        try:
            self.exemplars = exemplars or ExemplarSet.load(EXEMPLAR_FILE)
            self.calibration = calibration or TwoPlaneCalibration.load(CALIBRATION_FILE)
        except (OSError, ValueError, KeyError) as exc:
            raise IrasError(
                f"vision exemplars or calibration unusable ({exc}); run `iras vision train`"
            ) from None
        if fixtures_xy is None:
            fixtures_xy = fixture_points(load_cell())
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
        candidates = order_blobs(
            [b for b in blobs if not b.touches_border],
            self.exemplars,
            model,
            hint_xy,
            avoid,
            self.avoid_radius[model],
        )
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
        measured = measured_objects(trace.looks)
        overhead_reasons: list[tuple[str, str]] = []
        for b, looks in visited:
            failed = unexplained_failures(looks, measured)
            reasons.extend(failed)
            if b.overlap and (
                failed or len(objects_of_blob(measured_objects(looks), b, blobs)) < 2
            ):
                overhead_reasons.append(blob_overlap(b, len(looks)))
        overhead_reasons.extend(blob_overlap(b, 0) for b in unvisited if b.overlap)
        reasons.extend(overhead_reasons)
        if reasons:
            reasons.sort(key=lambda r: _REASON_RANK.index(r[0]))
            raise SensingFailure(part, reasons[0][0], reasons[0][1])
        avoided = [
            r
            for lk in trace.looks
            for r in lk.results
            if r.failure is None and r.part == model and is_avoided(r, avoid)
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
        the blob beside a neighbour that a view measured
        (:func:`~iras.sensing.looks.beside_views`), else points of its principal axis towards
        either end (:func:`~iras.sensing.looks.axis_views`).

        Returns:
            the first clean component of ``model`` whose outline holds no ``avoid`` point
            (None: not found), and the looks taken.
        """
        looks = self.look(
            b.xy, model, trace, avoid=avoid, max_images=self.max_looks - len(trace.looks)
        )
        hit = wanted_component(looks, model, avoid)
        if hit is not None or any(lk.blocked for lk in looks):
            return hit, looks
        axis = axis_views(b, hint_xy, avoid)
        while self.max_looks > len(trace.looks):
            measured = measured_objects(looks)
            own = objects_of_blob(measured, b, blobs)
            # A blob too large for one part holds two objects at least.
            if not (merged_or_cut(looks, measured, b, blobs) or (b.overlap and len(own) < 2)):
                break
            pending = [
                xy
                for xy in beside_views(b, [outline(m) for m in own]) + axis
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
            hit = wanted_component(more, model, avoid)
            if hit is not None or any(lk.blocked for lk in more):
                return hit, looks
        return None, looks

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
            r = judge(tuple(xy), img, obs, classes, self.min_gripper_area)
            results.append(r)
            if (
                want is not None
                and r.failure is None
                and r.part == want
                and not is_avoided(r, avoid)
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
            r for r in results if r.failure is None and r.part == want and not is_avoided(r, avoid)
        ]
        earlier = trace.looks if trace is not None else [look]
        measured = measured_objects(earlier)
        pool = found or [
            r
            for r in results
            if r.failure is not None
            and r.obs.component is not None
            and not is_explained(look, r, measured)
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
        assert pose is not None and r.pose_class is not None  # a clean component has both
        gripper_ms = sum(lk.ms for lk in trace.looks)
        look = next(lk for lk in trace.looks if any(x is r for x in lk.results))
        bounds = vision_bounds(
            float(pose.xy[0]),
            float(pose.xy[1]),
            float(pose.theta),
            pose.corners_world,
            float(pose.rms),
            look.image.camera.T_world_camera,
            self.noise.camera_xy_m,
            self.noise.camera_theta_rad,
        )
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
            bounds=bounds,
        )
