"""The training session (``iras vision train``): overhead calibration and pose exemplars.

Like the paper's training session, this is where truth is allowed in: the simulated cameras
render calibration targets at known heights and parts placed in known stable poses, and the
pipelines' measurements are averaged into

- the two-plane calibration of the overhead camera (:mod:`iras.sensing.calibration`),
- one :class:`~iras.sensing.exemplars.Exemplar` per stable pose class: the mean 4-D feature
  vector and its spread over many views (random yaw, camera offsets as the overhead
  centroid leaves them, camera yaw, noise and lighting), one outline template per face
  variant (corners in the canonical placement frame, their heights from the renderer's
  depth map), and the class's overhead blob areas.

The cameras come in through the camera port (:mod:`iras.interfaces.camera`): the caller
hands in a :class:`~iras.interfaces.camera.TrainingStudio` (the simulator's is
:class:`iras.sim.cameras.SimulatedStudio`), and this module places the
:class:`~iras.interfaces.camera.SceneObject` s itself. No module of :mod:`iras.sensing`
imports the simulator; the run-time pipelines get images and camera models.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np

from iras.errors import IrasError
from iras.geometry import load_part, placement_transform, stable_pose_classes
from iras.geometry.cell import load_cell
from iras.geometry.stable_poses import StablePoseClass, canonicalize, part_symmetries
from iras.geometry.transforms import make_transform
from iras.interfaces.camera import SceneObject, TrainingStudio
from iras.sensing.calibration import TwoPlaneCalibration, calibrate_two_plane
from iras.sensing.exemplars import (
    CALIBRATION_FILE,
    EXEMPLAR_FILE,
    Exemplar,
    ExemplarSet,
    Template,
    spread_of,
    world_polygon,
)
from iras.sensing.gripper import analyse_gripper_image
from iras.sensing.overhead import analyse_overhead_image

#: Radius of the camera offsets from the part's centre of mass in training views (m):
#: about what the overhead centroid leaves.
TRAIN_OFFSET = 0.012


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
    is the part resting on that face, which canonicalizes to the same class and yaw."""
    c = part.center_mass
    out = []
    for face in cls.faces:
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


def train_exemplars(
    studio: TrainingStudio,
    views_per_face: int = 16,
    template_views: int = 6,
    overhead_views: int = 8,
    seed: int = 0,
    parts: tuple[str, ...] = ("block", "peg"),
    progress: Callable[[str], None] | None = None,
) -> tuple[ExemplarSet, TwoPlaneCalibration]:
    """Render training views of every stable pose class and average them into exemplars.

    Args:
        studio: the cameras (:class:`iras.sim.cameras.SimulatedStudio` for the simulated cell).
        views_per_face: gripper views per face variant (features).
        template_views: of those, how many also give the outline template (depth render).
        overhead_views: overhead views per class (blob areas).
        seed: seed of the poses, offsets and image noise.
        parts: the parts to train.
        progress: called with a line per class.

    Raises:
        TrainingError: a view gives no polygon or fiducial, or the corner count is unstable.
    """
    rng = np.random.default_rng(seed)
    gr = studio.gripper
    oh = studio.overhead
    calib = calibrate_overhead(studio, seed)
    height = gripper_camera_height()
    region = load_cell().area("throw_region")
    out = []
    for name in parts:
        part = load_part(name)
        for cls in stable_pose_classes(part):
            feats, templates, faces_done = [], [], []
            for face, S_hat in face_variants(part, cls):
                acc = []
                for k in range(views_per_face):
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
                    if (
                        got_cls.name != cls.name
                        or abs(math.remainder(got_yaw - yaw, 2 * math.pi)) > 1e-6
                    ):
                        raise TrainingError(
                            f"{cls.name}/{face}: the view does not canonicalize to its class and yaw"
                        )
                    img = gr.render([obj], Tc, rng)
                    obs = analyse_gripper_image(img.pixels)
                    if (
                        obs.polygon is None
                        or obs.fiducial_corner is None
                        or obs.component.touches_border
                    ):
                        raise TrainingError(
                            f"{cls.name}/{face}: view {k} shows no polygon, fiducial or is cut off"
                        )
                    feats.append(obs.features)
                    if k < template_views:
                        _, depth = gr.render_depth([obj], Tc)
                        acc.append(_template_sample(obs, img.camera, depth, xy, yaw))
                n_mode = int(np.bincount([len(a[0]) for a in acc]).argmax())
                good = [a for a in acc if len(a[0]) == n_mode]
                if len(good) < max(2, len(acc) // 2):
                    raise TrainingError(
                        f"{cls.name}/{face}: corner counts vary across views: {[len(a[0]) for a in acc]}"
                    )
                corners = np.mean([g[0] for g in good], axis=0)
                heights = np.mean([g[1] for g in good], axis=0)
                convex = np.mean([g[2] for g in good], axis=0) > 0.5
                fid = np.mean([g[3] for g in good], axis=0)
                templates.append(Template(face, corners, heights, convex, fid))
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
            )
            out.append(ex)
            if progress:
                progress(
                    f"{cls.name}: faces {','.join(faces_done)}, features {np.round(mean, 1).tolist()} "
                    f"± {np.round(ex.spread, 2).tolist()}, corners {len(templates[0].corners)}, "
                    f"overhead area {ex.overhead_area[1]:.0f} px"
                )
    meta = {
        "views_per_face": views_per_face,
        "template_views": template_views,
        "seed": seed,
        "overhead_views": overhead_views,
        "train_offset_m": TRAIN_OFFSET,
    }
    return ExemplarSet(tuple(out), height, meta), calib


def _template_sample(obs, camera, depth, xy, yaw):
    """One view's outline in the canonical frame: corners, heights, convexity, fiducial."""
    poly = obs.polygon
    n = len(poly.corners)
    cam_z = camera.T_world_camera[2, 3]
    h_img = np.empty(n)
    H, W = depth.shape
    for k, (u, v) in enumerate(poly.corners):
        i, j = round(v), round(u)
        win = depth[max(i - 3, 0) : min(i + 4, H), max(j - 3, 0) : min(j + 4, W)]
        h_img[k] = cam_z - float(win.min()) if np.isfinite(win.min()) else 0.0
    _, _, _, f, perm = world_polygon(obs, camera, h_img)
    Cw = camera.backproject_to_plane(poly.corners, h_img)[:, :2][perm]
    c, s = math.cos(-yaw), math.sin(-yaw)
    R = np.array([[c, -s], [s, c]])
    M = (Cw - xy) @ R.T
    order = [(f + k) % n for k in range(n)]
    fid_w = camera.backproject_to_plane(np.array([obs.fiducial_uv]), float(h_img.max()))[0, :2]
    return M[order], h_img[perm][order], poly.convex[perm][order].astype(float), (fid_w - xy) @ R.T


def train(
    studio: TrainingStudio,
    views_per_face: int = 16,
    seed: int = 0,
    exemplar_path: str | Path = EXEMPLAR_FILE,
    calibration_path: str | Path = CALIBRATION_FILE,
    progress: Callable[[str], None] | None = None,
) -> tuple[ExemplarSet, TwoPlaneCalibration]:
    """Calibrate with ``studio``'s cameras, train and store both results
    (``iras/data/exemplars/`` by default)."""
    ex, calib = train_exemplars(studio, views_per_face=views_per_face, seed=seed, progress=progress)
    ex.save(exemplar_path)
    Path(calibration_path).parent.mkdir(parents=True, exist_ok=True)
    calib.save(calibration_path)
    return ex, calib
