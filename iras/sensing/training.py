"""The training session (``iras vision train``): overhead calibration and pose exemplars.

Like the paper's training session, this is where truth is allowed in: the simulated cameras
render calibration targets at known heights and parts placed in known stable poses, and the
pipelines' measurements are averaged into

- the two-plane calibration of the overhead camera (:mod:`iras.sensing.calibration`),
- one :class:`~iras.sensing.exemplars.Exemplar` per stable pose class: the mean 4-D feature
  vector and its spread over many views (random yaw, camera offsets as the overhead
  centroid leaves them, camera yaw, noise and lighting), one outline template per face
  variant (corners in the canonical placement frame, their heights from the renderer's
  depth map, the centroids of its fiducial mark and holes), and the class's overhead blob
  areas.

Every shipped part model is trained (:func:`iras.geometry.parts.known_parts`) unless the
caller names some; each part's views draw from their own seeded generator
(:func:`part_rng`), so a part's exemplars are the same whichever parts are trained with it.
The fiducial of a view is the dark mark nearest where the part file puts the fiducial of
the face looking up (the truth of the view), the holes are the other marks.

The cameras come in through the camera port (:mod:`iras.interfaces.camera`): the caller
hands in a :class:`~iras.interfaces.camera.TrainingStudio` (the simulator's is
:class:`iras.sim.studio.SimulatedStudio`), and this module places the
:class:`~iras.interfaces.camera.SceneObject` s itself. No module of :mod:`iras.sensing`
imports the simulator; the run-time pipelines get images and camera models.
"""

from __future__ import annotations

import math
import time
import zlib
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from iras.errors import IrasError
from iras.geometry import load_part, placement_transform, stable_pose_classes
from iras.geometry.cell import load_cell
from iras.geometry.parts import known_parts
from iras.geometry.stable_poses import StablePoseClass, canonicalize, part_symmetries
from iras.geometry.transforms import make_transform
from iras.interfaces.camera import SceneObject, TrainingStudio
from iras.sensing.calibration import TwoPlaneCalibration, calibrate_two_plane
from iras.sensing.exemplars import (
    Exemplar,
    ExemplarSet,
    Template,
    spread_of,
    theta_period,
    world_polygon,
    xy_ambiguity,
)
from iras.sensing.gripper import analyse_gripper_image
from iras.sensing.overhead import analyse_overhead_image
from iras.sensing.tolerances import FIDUCIAL_MIN_UP, MARK_MATCH_TOL

#: Radius of the camera offsets from the part's centre of mass in training views (m):
#: about what the overhead centroid leaves.
TRAIN_OFFSET = 0.012
#: Views of a face variant drawn at most this many times the views wanted (views cut off by
#: the image border are drawn again).
MAX_VIEW_TRIES = 3


class TrainingError(IrasError):
    """The training views do not give a consistent exemplar."""

    exit_code = 1


def gripper_camera_height() -> float:
    """``cell.json`` ``cameras.gripper_camera_height`` (m)."""
    return float(load_cell().cameras.get("gripper_camera_height", 0.45))


def calibrate_overhead(studio: TrainingStudio, seed: int = 0) -> TwoPlaneCalibration:
    """Render the calibration planes of ``studio`` with its overhead camera and fit the
    two-plane calibration; marker detections are matched to the grid through the camera's
    *nominal* pose (the design, without its tilt)."""
    r = studio.overhead
    nominal = studio.nominal_overhead_camera()
    rng = np.random.default_rng(seed)
    views = []
    for target in studio.calibration_targets():
        xy = target.marker_xy
        img = r.render([target.object], None, rng)
        pred, _ = nominal.project(np.column_stack([xy, np.full(len(xy), target.z)]))
        views.append((float(target.z), img.pixels, xy, pred))
    return calibrate_two_plane(views)


def face_variants(part, cls: StablePoseClass) -> list[tuple[str, np.ndarray]]:
    """``(face, S_hat)`` per face of the class: ``placement_transform(cls, yaw, xy) @ S_hat``
    is the part resting on that face, which canonicalizes to the same class and yaw.

    A class resting on a facet of the convex hull (an edge and a tip, say: ``hull1``) has
    one variant per facet its symmetries make equivalent (named ``hull1``, ``hull1.2``, ...):
    each may show other fiducials from above."""
    c = part.center_mass
    out = []
    if cls.face not in part.faces:
        seen: list[np.ndarray] = []
        for S in part_symmetries(part):
            n = S.T @ cls.normal  # the facet normal that S turns onto the class's
            if any(float(np.dot(n, m)) > 1 - 1e-9 for m in seen):
                continue
            seen.append(n)
            name = cls.face if len(seen) == 1 else f"{cls.face}.{len(seen)}"
            out.append((name, make_transform(S, c - S @ c)))
        return out
    for face in cls.faces:
        if face not in part.faces or part.faces[face].kind != "plane":
            raise TrainingError(
                f"{part.name}: pose class {cls.name} rests on {face!r}, which is not a planar "
                "named face of the part"
            )
        n = part.faces[face].normal
        for S in part_symmetries(part):
            if np.dot(S @ n, cls.normal) > 1 - 1e-9:
                out.append((face, make_transform(S, c - S @ c)))
                break
    return out


def _view(studio, part, cls, S_hat, yaw, xy, cam_xy, cam_yaw, height):
    T = placement_transform(cls, yaw, xy) @ S_hat
    obj = SceneObject(part.name, part.mesh, T, part)
    return obj, studio.gripper_camera_pose(cam_xy[0], cam_xy[1], height, cam_yaw)


def part_rng(seed: int, part: str) -> np.random.Generator:
    """The training views' generator of one part: from the seed and the part's name, so that
    a part's exemplars do not depend on which other parts are trained with it."""
    return np.random.default_rng([int(seed), zlib.crc32(part.encode("utf-8"))])


def visible_fiducial_xy(part, T_world_part: np.ndarray) -> np.ndarray | None:
    """World x, y of the centroid of the fiducial mark on the face that looks most nearly
    up (the top face; in a class resting on a hull facet, a tilted face), None when no
    fiducial's face is within :data:`FIDUCIAL_MIN_UP` of up: the truth the training views
    are checked against."""
    R, t = T_world_part[:3, :3], T_world_part[:3, 3]
    best, best_up = None, FIDUCIAL_MIN_UP
    for f in part.fiducials:
        face = part.faces.get(f.face)
        if face is None or face.kind != "plane":
            continue
        up = float((R @ face.normal)[2])
        if up > best_up + 1e-9:
            best, best_up = f, up
    if best is None:
        return None
    return (R @ np.asarray(best.vertices, dtype=float).mean(axis=0) + t)[:2]


def train_exemplars(
    studio: TrainingStudio,
    views_per_face: int = 16,
    template_views: int = 6,
    overhead_views: int = 8,
    seed: int = 0,
    parts: Sequence[str] | None = None,
    progress: Callable[[str], None] | None = None,
    calibration: TwoPlaneCalibration | None = None,
) -> tuple[ExemplarSet, TwoPlaneCalibration]:
    """Render training views of every stable pose class and average them into exemplars.

    Args:
        studio: the cameras (:class:`iras.sim.studio.SimulatedStudio` for the simulated cell).
        views_per_face: gripper views per face variant (features).
        template_views: of those, how many also give the outline template (depth render).
        overhead_views: overhead views per class (blob areas).
        seed: seed of the poses, offsets and image noise (each part's views draw from
            :func:`part_rng`).
        parts: the part models to train (every shipped model,
            :func:`iras.geometry.parts.known_parts`, when None).
        progress: called with a line per class and one per part (with its seconds).
        calibration: the overhead calibration to use (calibrated from ``studio`` when None).

    The set's ``meta["seconds_per_part"]`` holds each part's training time.

    Raises:
        TrainingError: a view gives no polygon or fiducial, or the corner count is unstable.
    """
    parts = list(known_parts() if parts is None else parts)
    calib = calibration or calibrate_overhead(studio, seed)
    height = gripper_camera_height()
    region = load_cell().area("throw_region")
    out = []
    seconds = {}
    for name in parts:
        t0 = time.perf_counter()
        part = load_part(name)
        rng = part_rng(seed, name)
        for cls in stable_pose_classes(part):
            out.append(
                _train_class(
                    studio,
                    part,
                    cls,
                    rng,
                    calib,
                    height,
                    region,
                    views_per_face,
                    template_views,
                    overhead_views,
                    progress,
                )
            )
        seconds[name] = round(time.perf_counter() - t0, 2)
        if progress:
            progress(f"{name}: {seconds[name]:.1f} s")
    meta = {
        "views_per_face": views_per_face,
        "template_views": template_views,
        "seed": seed,
        "overhead_views": overhead_views,
        "train_offset_m": TRAIN_OFFSET,
        "seconds_per_part": seconds,
    }
    return ExemplarSet(tuple(out), height, meta), calib


def _train_class(
    studio,
    part,
    cls,
    rng,
    calib,
    height,
    region,
    views_per_face,
    template_views,
    overhead_views,
    progress,
) -> Exemplar:
    gr = studio.gripper
    oh = studio.overhead
    name = part.name
    feats, templates, faces_done = [], [], []
    for face, S_hat in face_variants(part, cls):
        acc = []
        k = tries = 0
        while k < views_per_face:
            tries += 1
            yaw = float(rng.uniform(-math.pi, math.pi))
            xy = np.array([rng.uniform(0.6, 0.9), rng.uniform(-0.2, 0.2)])
            r, a = TRAIN_OFFSET * math.sqrt(rng.uniform()), rng.uniform(0, 2 * math.pi)
            cam_xy = xy + r * np.array([math.cos(a), math.sin(a)])
            cam_yaw = float(rng.choice([0.0, math.pi / 2, -math.pi / 2, math.pi])) + float(
                rng.normal(0, 0.02)
            )
            obj, Tc = _view(studio, part, cls, S_hat, yaw, xy, cam_xy, cam_yaw, height)
            T = obj.T_world_object
            got_cls, got_yaw, _ = canonicalize(part, T)
            if got_cls.name != cls.name or abs(math.remainder(got_yaw - yaw, 2 * math.pi)) > 1e-6:
                raise TrainingError(
                    f"{cls.name}/{face}: the view does not canonicalize to its class and yaw"
                )
            fid_true = visible_fiducial_xy(part, T)
            if fid_true is None:
                raise TrainingError(
                    f"{cls.name}/{face}: no fiducial mark on a face looking up (within "
                    f"{math.degrees(math.acos(FIDUCIAL_MIN_UP)):.0f} deg of up)"
                )
            img = gr.render([obj], Tc, rng)
            obs = analyse_gripper_image(img.pixels)
            if obs.polygon is not None and obs.component.touches_border:
                # A part too long for this camera offset and yaw: the run-time look
                # re-centres on a cut component, so such views are drawn again.
                if tries > MAX_VIEW_TRIES * views_per_face:
                    raise TrainingError(
                        f"{cls.name}/{face}: {tries - k} of {tries} views are cut off by the "
                        "gripper camera's image border: the part is too large for its view "
                        f"from cameras.gripper_camera_height = {height:.3f} m"
                    )
                continue
            if obs.polygon is None or not obs.marks_uv:
                raise TrainingError(f"{cls.name}/{face}: view {k} shows no polygon or no mark")
            feats.append(obs.features)
            if k < template_views:
                _, depth = gr.render_depth([obj], Tc)
                acc.append(_template_sample(obs, img.camera, depth, xy, yaw, fid_true, cls.name))
            k += 1
        n_mode = int(np.bincount([len(a[0]) for a in acc]).argmax())
        h_mode = int(np.bincount([len(a[4]) for a in acc]).argmax())
        good = [a for a in acc if len(a[0]) == n_mode and len(a[4]) == h_mode]
        if len(good) < max(2, len(acc) // 2):
            raise TrainingError(
                f"{cls.name}/{face}: corner or hole counts vary across views: "
                f"{[(len(a[0]), len(a[4])) for a in acc]}"
            )
        corners = np.mean([g[0] for g in good], axis=0)
        heights = np.mean([g[1] for g in good], axis=0)
        convex = np.mean([g[2] for g in good], axis=0) > 0.5
        fid = np.mean([g[3] for g in good], axis=0)
        holes = _mean_points([g[4] for g in good])
        templates.append(Template(face, corners, heights, convex, fid, holes))
        faces_done.append(face)
    F = np.array(feats)
    mean = F.mean(axis=0)
    areas = []
    for _ in range(overhead_views):
        yaw = float(rng.uniform(-math.pi, math.pi))
        xy = (
            rng.uniform(region.x_min, region.x_max),
            rng.uniform(region.y_min, region.y_max),
        )
        obj = SceneObject(name, part.mesh, placement_transform(cls, yaw, xy), part)
        _, blobs = analyse_overhead_image(oh.render([obj], None, rng).pixels, calib)
        areas.append(blobs[0].area)
    ex = Exemplar(
        cls.name,
        name,
        mean,
        spread_of(F, mean),
        float(cls.height),
        tuple(templates),
        (float(min(areas)), float(np.mean(areas)), float(max(areas))),
        len(F),
        theta_period(tuple(templates)),
        xy_ambiguity(tuple(templates)),
    )
    if progress:
        progress(
            f"{cls.name}: faces {','.join(faces_done)}, features {np.round(mean, 1).tolist()} "
            f"± {np.round(ex.spread, 2).tolist()}, corners {len(templates[0].corners)}, "
            f"holes {len(templates[0].holes_xy)}, overhead area {ex.overhead_area[1]:.0f} px"
        )
    return ex


def _mean_points(views: list[np.ndarray]) -> np.ndarray:
    """Average point sets of several views, each matched point by point (nearest) to the
    first view's."""
    ref = np.asarray(views[0], dtype=float).reshape(-1, 2)
    if not len(ref):
        return ref
    acc = np.zeros_like(ref)
    for v in views:
        v = np.asarray(v, dtype=float).reshape(-1, 2)
        d = np.linalg.norm(ref[:, None, :] - v[None, :, :], axis=2)
        acc += v[np.argmin(d, axis=1)]
    return acc / len(views)


def _template_sample(obs, camera, depth, xy, yaw, fid_true_xy, cls_name):
    """One view's outline in the canonical frame: corners (starting at the convex corner
    nearest the fiducial), heights, convexity, fiducial, holes. The fiducial is the mark
    nearest the true one (``fid_true_xy``, world)."""
    poly = obs.polygon
    n = len(poly.corners)
    cam_z = camera.T_world_camera[2, 3]
    h_img = np.empty(n)
    H, W = depth.shape
    for k, (u, v) in enumerate(poly.corners):
        i, j = round(v), round(u)
        win = depth[max(i - 3, 0) : min(i + 4, H), max(j - 3, 0) : min(j + 4, W)]
        h_img[k] = cam_z - float(win.min()) if np.isfinite(win.min()) else 0.0
    _, _, _, _, perm = world_polygon(obs, camera, h_img)
    Cw = camera.backproject_to_plane(poly.corners, h_img)[:, :2][perm]
    c, s = math.cos(-yaw), math.sin(-yaw)
    R = np.array([[c, -s], [s, c]])
    M = (Cw - xy) @ R.T
    marks_w = camera.backproject_to_plane(np.asarray(obs.marks_uv), float(h_img.max()))[:, :2]
    marks = (marks_w - xy) @ R.T
    fid_true = (np.asarray(fid_true_xy) - xy) @ R.T
    d = np.linalg.norm(marks - fid_true, axis=1)
    jf = int(np.argmin(d))
    if d[jf] > MARK_MATCH_TOL:
        raise TrainingError(
            f"{cls_name}: no dark mark where the fiducial is ({1000 * d[jf]:.1f} mm off)"
        )
    fid = marks[jf]
    holes = np.delete(marks, jf, axis=0)
    convex = poly.convex[perm]
    cand = [k for k in range(n) if convex[k]] or list(range(n))
    f = min(cand, key=lambda k: float(np.linalg.norm(M[k] - fid)))
    order = [(f + k) % n for k in range(n)]
    return M[order], h_img[perm][order], convex[order].astype(float), fid, holes


def train(
    studio: TrainingStudio,
    views_per_face: int = 16,
    seed: int = 0,
    *,
    exemplar_path: str | Path,
    calibration_path: str | Path,
    progress: Callable[[str], None] | None = None,
    parts: Sequence[str] | None = None,
    **options,
) -> tuple[ExemplarSet, TwoPlaneCalibration]:
    """Calibrate with ``studio``'s cameras, train and store both results in the files named
    (``iras vision train`` keeps them in the cache instead: :mod:`iras.harness.vision`).

    ``parts`` None trains every shipped model and replaces the stored set; a list of models
    trains those only and replaces their exemplars in the stored set, keeping the others'
    (when the stored set was trained at the same camera height). ``options`` go to
    :func:`train_exemplars` (``template_views``, ``overhead_views``, ``calibration``).
    """
    ex, calib = train_exemplars(
        studio,
        views_per_face=views_per_face,
        seed=seed,
        parts=parts,
        progress=progress,
        **options,
    )
    if parts is not None:
        try:
            old = ExemplarSet.load(exemplar_path)
        except (OSError, ValueError, KeyError):
            old = None
        if old is not None and abs(old.camera_height - ex.camera_height) < 1e-9:
            seconds = dict(old.meta.get("seconds_per_part", {}))
            seconds.update(ex.meta["seconds_per_part"])
            ex = old.merged(ex)
            ex.meta["seconds_per_part"] = seconds
    ex.save(exemplar_path)
    Path(calibration_path).parent.mkdir(parents=True, exist_ok=True)
    calib.save(calibration_path)
    return ex, calib
