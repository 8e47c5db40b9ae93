"""The 2-D vision module as a :class:`~iras.interfaces.sensor.Sensor` (Sec. IX).

:class:`VisionSensor` locates a part with the cell's two cameras and nothing else: one
overhead image (blobs and their world x, y through the two-plane calibration), then, blob by
blob (nearest the hint first, else the blob whose overhead area best fits the part), one
gripper-camera image straight above the blob (``cell.take_image("gripper", at_xy=...)``),
classified into a part and stable pose class by the exemplars; the first blob that is the
asked-for part gives its pose (x, y of the centre of mass, theta, as
:func:`iras.geometry.placement_transform` takes them). It never reads the world state.

When the part is not found it raises :class:`~iras.errors.SensingFailure` with the reason,
most telling first: ``"overlap"`` (a gripper view whose component fits no exemplar and is as
large as a part, shows two fiducial marks, or has another object within a few pixels; the overhead image only hints at it: a blob too
large for one part is still looked at, since the gripper camera resolves gaps the overhead
camera merges), ``"out_of_view"`` (a blob cut by the
image border, or a gripper view that stays cut after re-centring), ``"no_match"`` (a
component that matches no exemplar, or whose corners do not fit its class's outline),
``"unreachable_view"`` (the arm cannot put the camera above a blob), ``"not_found"``.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from iras.errors import IrasError, SensingFailure, UnknownPart
from iras.interfaces.sensor import PartDetection
from iras.sensing.calibration import TwoPlaneCalibration
from iras.sensing.exemplars import (
    CALIBRATION_FILE,
    EXEMPLAR_FILE,
    ExemplarSet,
    PoseEstimate,
    classify,
    estimate_pose,
)
from iras.sensing.gripper import GripperObservation, analyse_gripper_image, segment
from iras.sensing.overhead import Blob, analyse_overhead_image
from iras.sensing.tolerances import (
    CAMERA_HEIGHT_TOL,
    FIXTURE_RADIUS,
    MAX_CORNER_RMS,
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


class VisionSensor:
    """Locate parts from images (see the module docstring).

    Args:
        cell: a :class:`~iras.interfaces.cell.CellInterface` whose ``take_image("overhead")``
            and ``take_image("gripper", at_xy=(x, y))`` return
            :class:`~iras.sim.cameras.CameraImage`-like objects (``pixels``, ``camera``).
        exemplars: the trained exemplars (``iras/data/exemplars/exemplars.json`` when None).
        calibration: the overhead calibration (``overhead_calibration.json`` when None).
        fixtures_xy: world x, y of fixtures whose blobs to ignore (cell.json's when None).
        max_looks: at most this many gripper looks per ``locate``.
    """

    source = "vision"

    def __init__(
        self,
        cell,
        exemplars: ExemplarSet | None = None,
        calibration: TwoPlaneCalibration | None = None,
        fixtures_xy: list[tuple[float, float]] | None = None,
        max_looks: int = 6,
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
        self.max_looks = int(max_looks)
        self.parts = sorted({e.part for e in self.exemplars.exemplars})
        self.max_part_area = max(e.overhead_area[2] for e in self.exemplars.exemplars)
        self.min_gripper_area = min(e.mean[0] for e in self.exemplars.exemplars)
        self.last_trace: LocateTrace | None = None

    # -- the Sensor protocol ---------------------------------------------------------------

    def locate(self, part: str, hint_xy: tuple[float, float] | None = None) -> PartDetection:
        """Locate ``part`` (see the module docstring).

        Raises:
            UnknownPart: no exemplars for ``part``.
            SensingFailure: the part could not be located (reason as above).
        """
        if part not in self.parts:
            raise UnknownPart(part, self.parts)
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
        candidates = self._order([b for b in blobs if not b.touches_border], part, hint_xy)
        for b in candidates[: self.max_looks]:
            looks = self.look(b.xy, part, trace)
            for look in reversed(looks):  # the re-centred look, when there is one, first
                for r in look.results:
                    if r.failure is None and r.part == part:
                        return self._detection(part, r, b, trace, t_start)
            for look in looks:
                if look.failure is not None:
                    reasons.append(look.failure)
                reasons.extend(r.failure for r in look.results if r.failure is not None)
        if not blobs:
            raise SensingFailure(
                part, "not_found", "the overhead image shows no object on the table"
            )
        if reasons:
            reasons.sort(key=lambda r: _REASON_RANK.index(r[0]))
            raise SensingFailure(part, reasons[0][0], reasons[0][1])
        raise SensingFailure(
            part, "not_found", f"{len(trace.looks)} object(s) looked at, none is {part!r}"
        )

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
    ) -> list[GripperLook]:
        """Put the gripper camera above ``xy`` and analyse its image: the components fully
        in view, nearest the image centre first, until one is ``want`` (all when None).
        When ``want`` was found far from the image centre, or not found while a component
        was cut by the border or refused far from the centre, the camera is put straight
        above that component once more.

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
            r = self._judge(tuple(xy), img, obs)
            results.append(r)
            if want is not None and r.failure is None and r.part == want:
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
        found = [r for r in results if r.failure is None and r.part == want]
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
        return [look, *self.look(new_xy, want, trace, recentre=False)]

    def _judge(self, xy, img, obs: GripperObservation) -> ComponentResult:
        ex, d2, ranking = classify(obs.features, self.exemplars)
        if obs.crowded:
            return ComponentResult(
                obs,
                d2=d2,
                failure=(
                    "overlap",
                    f"at ({xy[0]:.3f}, {xy[1]:.3f}): another object touches this one, too close to measure its outline",
                ),
            )
        if ex is None or obs.n_fiducials > 1:
            big = obs.area >= OVERLAP_AREA_FRACTION * self.min_gripper_area
            reason = "overlap" if (big or obs.n_fiducials > 1) else "no_match"
            why = (
                f"{obs.n_fiducials} fiducial marks in one component"
                if obs.n_fiducials > 1
                else f"features {np.round(obs.features, 1).tolist()} match no exemplar (nearest {ranking[0][0]}, d2 = {d2:.1f})"
            )
            return ComponentResult(
                obs, d2=d2, failure=(reason, f"at ({xy[0]:.3f}, {xy[1]:.3f}): {why}")
            )
        if obs.fiducial_corner is None:
            # Every stable pose shows a fiducial from above: something covers it.
            return ComponentResult(
                obs,
                ex.pose_class,
                ex.part,
                d2,
                None,
                (
                    "overlap",
                    f"at ({xy[0]:.3f}, {xy[1]:.3f}): looks like {ex.pose_class} but shows no fiducial mark near a corner (covered by another part?)",
                ),
            )
        if obs.n_marks > obs.n_holes + 1:
            return ComponentResult(
                obs,
                ex.pose_class,
                ex.part,
                d2,
                None,
                (
                    "overlap",
                    f"at ({xy[0]:.3f}, {xy[1]:.3f}): looks like {ex.pose_class} but shows {obs.n_marks} dark marks where one part shows {obs.n_holes + 1} (another part on it?)",
                ),
            )
        pose = estimate_pose(obs, img.camera, ex)
        if pose is None:
            return ComponentResult(
                obs,
                ex.pose_class,
                ex.part,
                d2,
                None,
                ("no_match", f"{ex.pose_class}: no outline template with {obs.n_corners} corners"),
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
        self, part: str, r: ComponentResult, b: Blob, trace: LocateTrace, t_start: float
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
                "overhead_ms": trace.overhead_ms,
                "gripper_ms": gripper_ms,
                "looks": len(trace.looks),
                "face": pose.face,
                "theta_period": self.exemplars.by_class(r.pose_class).theta_period,
                "corner_rms_m": pose.rms,
                "theta_all_edges": pose.theta_all_edges,
                "d2": r.d2,
                "features": r.obs.features.tolist(),
                "blob_xy": list(b.xy),
                "wall_ms": (time.perf_counter() - t_start) * 1e3,
            },
        )

    def _order(self, blobs: list[Blob], part: str, hint_xy) -> list[Blob]:
        if hint_xy is not None:
            return sorted(blobs, key=lambda b: math.dist(b.xy, hint_xy))
        areas = [e.overhead_area[1] for e in self.exemplars.exemplars if e.part == part]

        def misfit(b: Blob) -> float:
            return min(abs(math.log(b.area / a)) for a in areas)

        return sorted(blobs, key=misfit)
