"""Simulated cameras of the cell (Sec. IX): pinhole models and a numpy rasterizer.

Two cameras look at the table: the overhead camera, fixed above the work area, and the
gripper-held camera, which the arm carries straight above a part with its image plane
parallel to the table. Both are :class:`CameraRenderer` objects (the cell attaches them with
``attach_camera``); ``render(objects, T_world_camera, rng)`` returns a :class:`CameraImage`:
8-bit grey pixels and the :class:`PinholeCamera` model (intrinsics and pose) they were taken
with. The sensing pipelines see only that. These implement the camera port
:mod:`iras.interfaces.camera`: :class:`CameraRenderer` is a
:class:`~iras.interfaces.camera.Renderer`, :class:`CameraImage` a
:class:`~iras.interfaces.camera.Snapshot`, :class:`PinholeCamera` a
:class:`~iras.interfaces.camera.CameraModel`; :class:`iras.sim.studio.SimulatedStudio` is the
:class:`~iras.interfaces.camera.TrainingStudio` that the vision training session is handed.

Rendering: the meshes of the scene objects are projected through the pinhole and
rasterized with a z-buffer (perspective-correct depth), ``supersample``² samples per pixel
inside the objects' bounding box (anti-aliased edges). Each triangle is shaded flat:
``albedo · occlusion · (ambient + (1 - ambient) · max(0, n·l))``, where ``occlusion`` is the
fraction of the sky each triangle sees past its own part (ambient occlusion, so that a hole
looks dark from above, as it does under real lights). Fiducial marks (the parts' triangles,
Fig. 15) are dark decals lifted a fraction of a millimetre off their face. The table top
(z = 0, cell.json's table rectangle) and the floor beyond it are analytic planes. Then a
lighting field (gain, linear gradient, vignetting), Gaussian blur and Gaussian noise, all
drawn from the ``rng`` the cell hands in, and quantization to ``uint8``.

Frames: OpenCV convention for the camera (x right, y down, z forward); world frame of the
cell (z up, table top at z = 0). Units: metres, pixels, grey levels.
"""

from __future__ import annotations

import functools
import math
import weakref
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import trimesh
from scipy import ndimage

from iras.errors import InvalidValue
from iras.geometry.cell import load_cell
from iras.geometry.transforms import rpy_to_matrix
from iras.interfaces.camera import SceneObject
from iras.types import Mat3, Mat4

#: The camera file.
CAMERAS_PATH = Path(__file__).resolve().parents[1] / "data" / "cameras.json"

#: Objects whose name starts with this are calibration targets (drawn with ``target_albedo``).
TARGET_PREFIX = "calibration_target"


@dataclass(frozen=True, eq=False)
class PinholeCamera:
    """A pinhole camera without distortion.

    Attributes:
        K: intrinsics (3x3): ``[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]`` (pixels).
        width, height: image size (pixels).
        T_world_camera: camera pose (4x4; x right, y down, z along the optical axis).
    """

    K: np.ndarray
    width: int
    height: int
    T_world_camera: np.ndarray

    def project(self, p_world: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixel coordinates ``(N, 2)`` (u, v) and depths ``(N,)`` (camera z, m) of world points."""
        p = np.atleast_2d(np.asarray(p_world, dtype=float))
        R, t = self.T_world_camera[:3, :3], self.T_world_camera[:3, 3]
        pc = (p - t) @ R
        z = pc[:, 2]
        uv = np.column_stack(
            [self.K[0, 0] * pc[:, 0] / z + self.K[0, 2], self.K[1, 1] * pc[:, 1] / z + self.K[1, 2]]
        )
        return uv, z

    def rays(self, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Ray origin (3,) and unit directions ``(N, 3)`` in the world for pixels ``(N, 2)``."""
        uv = np.atleast_2d(np.asarray(uv, dtype=float))
        d_cam = np.column_stack(
            [
                (uv[:, 0] - self.K[0, 2]) / self.K[0, 0],
                (uv[:, 1] - self.K[1, 2]) / self.K[1, 1],
                np.ones(len(uv)),
            ]
        )
        d = d_cam @ self.T_world_camera[:3, :3].T
        return self.T_world_camera[:3, 3].copy(), d / np.linalg.norm(d, axis=1, keepdims=True)

    def backproject_to_plane(self, uv: np.ndarray, z: float | np.ndarray) -> np.ndarray:
        """World points ``(N, 3)`` where the rays of pixels ``uv`` meet the planes ``z`` (m)."""
        o, d = self.rays(uv)
        s = (np.asarray(z, dtype=float) - o[2]) / d[:, 2]
        return o + s[:, None] * d


@dataclass(frozen=True, eq=False)
class CameraImage:
    """What a camera returns: the grey image and the camera it was taken with.

    Attributes:
        pixels: ``uint8`` array ``(height, width)``.
        camera: the camera model (intrinsics and the pose at the time of the shot).
        name: the camera's name (``"overhead"``, ``"gripper"``).
    """

    pixels: np.ndarray
    camera: PinholeCamera
    name: str = ""


@dataclass(frozen=True)
class RenderSettings:
    """Noise, blur and lighting of the renderer (see ``cameras.json`` ``rendering``)."""

    noise_sigma: float = 2.0
    blur_sigma: float = 0.6
    ambient: float = 0.6
    light_direction: tuple[float, float, float] = (0.3, 0.2, 1.0)
    gain_jitter: float = 0.05
    gradient_jitter: float = 0.05
    vignetting: float = 0.08
    table_albedo: float = 0.2
    floor_albedo: float = 0.05
    floor_z: float = -0.75
    part_albedo: float = 0.85
    fixture_albedo: float = 0.55
    fiducial_albedo: float = 0.08
    target_albedo: float = 0.9
    fiducial_lift: float = 0.0002
    occlusion_rays: int = 64
    table: tuple[float, float, float, float] = (0.25, 1.40, -0.80, 0.80)


@dataclass(frozen=True)
class CameraSpec:
    """One camera's entry of ``cameras.json``."""

    name: str
    K: np.ndarray = field(repr=False)
    width: int
    height: int
    supersample: int
    T_world_camera: np.ndarray | None = field(default=None, repr=False)
    T_world_camera_nominal: np.ndarray | None = field(default=None, repr=False)


def look_down_rotation(yaw: float = 0.0) -> Mat3:
    """Camera rotation looking straight down: camera z = world -z, camera x = world
    (cos yaw, sin yaw, 0)."""
    x = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    z = np.array([0.0, 0.0, -1.0])
    y = np.cross(z, x)
    return np.column_stack([x, y, z])


@functools.lru_cache(maxsize=4)
def load_camera_file(path: str = str(CAMERAS_PATH)) -> dict[str, Any]:
    """The parsed ``cameras.json`` (cached; :func:`iras.jsonfile.read_json_file`: a file that
    cannot be read as a JSON object is one line naming it)."""
    from iras.jsonfile import read_json_file

    return read_json_file(path, dict)


def _table_rect() -> tuple[float, float, float, float]:
    t = load_cell().table
    return (float(t.x_min), float(t.x_max), float(t.y_min), float(t.y_max))


def render_settings(**overrides: Any) -> RenderSettings:
    """Rendering settings from ``cameras.json``, with ``overrides`` (e.g. ``noise_sigma=0``)."""
    raw = dict(load_camera_file()["rendering"])
    raw["light_direction"] = tuple(raw["light_direction"])
    raw["table"] = _table_rect()
    raw.update(overrides)
    known = set(RenderSettings.__dataclass_fields__)
    bad = sorted(set(raw) - known)
    if bad:
        raise InvalidValue("render setting", bad[0], f"known settings: {', '.join(sorted(known))}")
    return RenderSettings(**raw)


def settings_for_noise(noise: Any) -> RenderSettings | None:
    """The rendering settings of a :class:`~iras.interfaces.noise.NoiseSpec`: ``cameras.json``'s
    with ``noise_sigma`` = ``pixel_sigma`` and ``blur_sigma`` = ``blur_px`` where those are
    set; None (the renderers' defaults) when neither is."""
    over = {}
    if noise is not None and noise.pixel_sigma is not None:
        over["noise_sigma"] = float(noise.pixel_sigma)
    if noise is not None and noise.blur_px is not None:
        over["blur_sigma"] = float(noise.blur_px)
    return render_settings(**over) if over else None


def camera_spec(name: str) -> CameraSpec:
    """The intrinsics (and, for the overhead camera, the pose) of camera ``name``."""
    data = load_camera_file()
    if name not in ("overhead", "gripper"):
        raise InvalidValue("camera name", name, "known cameras: overhead, gripper")
    c = data[name]
    K = np.array([[c["fx"], 0.0, c["cx"]], [0.0, c["fy"], c["cy"]], [0.0, 0.0, 1.0]])
    T = T_nom = None
    if name == "overhead":
        # Nominal: image u along world -y, v along world -x, looking down (yaw of camera x = -pi/2).
        R_nom = look_down_rotation(-math.pi / 2)
        T_nom = np.eye(4)
        T_nom[:3, :3] = R_nom
        T_nom[:3, 3] = c["position"]
        T = T_nom.copy()
        T[:3, :3] = R_nom @ rpy_to_matrix(c.get("tilt_rpy", [0.0, 0.0, 0.0]))
    return CameraSpec(name, K, int(c["width"]), int(c["height"]), int(c["supersample"]), T, T_nom)


# ---------------------------------------------------------------------------------------------
# Ambient occlusion per triangle (cached per mesh)

_OCCLUSION: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _ray_hits_any(origins: np.ndarray, dirs: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Möller–Trumbore: for each ray, whether it hits any triangle at t > 1e-6."""
    hit = np.zeros(len(origins), dtype=bool)
    v0, e1, e2 = tris[:, 0], tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]
    chunk = max(1, 200_000 // max(1, len(tris)))
    for s in range(0, len(origins), chunk):
        o, d = origins[s : s + chunk, None, :], dirs[s : s + chunk, None, :]
        p = np.cross(d, e2[None])
        det = np.einsum("rtk,tk->rt", p, e1)
        ok = np.abs(det) > 1e-12
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        tv = o - v0[None]
        u = np.einsum("rtk,rtk->rt", tv, p) * inv
        q = np.cross(tv, e1[None])
        v = np.einsum("rtk,rtk->rt", d, q) * inv
        t = np.einsum("tk,rtk->rt", e2, q) * inv
        h = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 1e-6)
        hit[s : s + chunk] = h.any(axis=1)
    return hit


def triangle_occlusion(mesh: trimesh.Trimesh, n_rays: int = 64) -> np.ndarray:
    """Fraction of the cosine-weighted hemisphere each triangle sees unblocked by its own mesh.

    Deterministic (a fixed spiral of directions); cached per mesh object.
    """
    cached = _OCCLUSION.get(mesh)
    if cached is not None and len(cached) == len(mesh.faces):
        return cached
    tris = np.asarray(mesh.triangles, dtype=float)
    normals = np.asarray(mesh.face_normals, dtype=float)
    centers = tris.mean(axis=1)
    # Cosine-weighted hemisphere directions around +z (golden-angle spiral).
    k = np.arange(n_rays) + 0.5
    r = np.sqrt(k / n_rays)
    phi = k * math.pi * (3 - math.sqrt(5))
    local = np.column_stack([r * np.cos(phi), r * np.sin(phi), np.sqrt(1 - r * r)])
    out = np.ones(len(tris))
    for i, (c, n) in enumerate(zip(centers, normals, strict=True)):
        a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        t1 = np.cross(n, a)
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(n, t1)
        dirs = local @ np.vstack([t1, t2, n])
        origins = np.repeat((c + 1e-6 * n)[None], n_rays, axis=0)
        out[i] = 1.0 - _ray_hits_any(origins, dirs, tris).mean()
    out.flags.writeable = False
    _OCCLUSION[mesh] = out
    return out


# ---------------------------------------------------------------------------------------------
# The rasterizer


@dataclass
class _Buffers:
    """Sample buffers of the supersampled crop: inverse depth and intensity."""

    r0: int
    c0: int
    s: int
    inv_z: np.ndarray
    value: np.ndarray


def _raster_triangles(buf: _Buffers, uv: np.ndarray, z: np.ndarray, values: np.ndarray) -> None:
    """Z-buffer the triangles ``uv (T, 3, 2)`` (pixels), depths ``z (T, 3)`` (m) into ``buf``.

    Edge functions and the inverse depth are affine in the sample coordinates, so each is a
    sum of a row and a column vector over the triangle's bounding box.
    """
    s = buf.s
    H, W = buf.inv_z.shape
    J = (uv[..., 0] - buf.c0 + 0.5) * s - 0.5
    Iv = (uv[..., 1] - buf.r0 + 0.5) * s - 0.5
    jmin = np.maximum(np.ceil(J.min(axis=1)), 0).astype(int)
    jmax = np.minimum(np.floor(J.max(axis=1)), W - 1).astype(int)
    imin = np.maximum(np.ceil(Iv.min(axis=1)), 0).astype(int)
    imax = np.minimum(np.floor(Iv.max(axis=1)), H - 1).astype(int)
    iz = 1.0 / z
    area = (J[:, 1] - J[:, 0]) * (Iv[:, 2] - Iv[:, 0]) - (J[:, 2] - J[:, 0]) * (Iv[:, 1] - Iv[:, 0])
    live = np.flatnonzero((jmax >= jmin) & (imax >= imin) & (np.abs(area) > 1e-12))
    for t in live:
        x, y = J[t], Iv[t]
        # w_k = a_k * col + b_k * row + c_k, the barycentric weight of vertex k.
        a = np.array([y[1] - y[2], y[2] - y[0], y[0] - y[1]]) / area[t]
        b = np.array([x[2] - x[1], x[0] - x[2], x[1] - x[0]]) / area[t]
        c = (
            np.array(
                [x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]]
            )
            / area[t]
        )
        xs = np.arange(jmin[t], jmax[t] + 1, dtype=float)
        ys = np.arange(imin[t], imax[t] + 1, dtype=float)[:, None]
        inside = (
            (a[0] * xs + (b[0] * ys + c[0]) >= 0)
            & (a[1] * xs + (b[1] * ys + c[1]) >= 0)
            & (a[2] * xs + (b[2] * ys + c[2]) >= 0)
        )
        sl = (slice(imin[t], imax[t] + 1), slice(jmin[t], jmax[t] + 1))
        inv = (a @ iz[t]) * xs + ((b @ iz[t]) * ys + c @ iz[t])
        win = inside & (inv > buf.inv_z[sl])
        buf.inv_z[sl][win] = inv[win]
        buf.value[sl][win] = values[t]


def _table_plane_xy(cam: PinholeCamera, uv: np.ndarray) -> np.ndarray:
    """World (x, y) where the rays of pixels ``uv (N, 2)`` meet z = 0 (NaN where they do not)."""
    R, o = cam.T_world_camera[:3, :3], cam.T_world_camera[:3, 3]
    Kinv = np.linalg.inv(cam.K)
    M = R @ Kinv  # pixel (u, v, 1) -> world direction
    dz = M[2, 0] * uv[:, 0] + M[2, 1] * uv[:, 1] + M[2, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(dz < -1e-12, -o[2] / dz, np.nan)
    x = o[0] + s * (M[0, 0] * uv[:, 0] + M[0, 1] * uv[:, 1] + M[0, 2])
    y = o[1] + s * (M[1, 0] * uv[:, 0] + M[1, 1] * uv[:, 1] + M[1, 2])
    return np.column_stack([x, y])


def _background(cam: PinholeCamera, settings: RenderSettings) -> np.ndarray:
    """Albedo x light of the table top (z = 0) or the floor beyond it, per pixel (H, W)."""
    H, W = cam.height, cam.width
    table_value = settings.table_albedo * float(_light_value(settings, np.array([0.0, 0.0, 1.0])))
    floor_value = settings.floor_albedo * settings.ambient
    x0, x1, y0, y1 = settings.table
    corners = np.array([[-0.5, -0.5], [W - 0.5, -0.5], [-0.5, H - 0.5], [W - 0.5, H - 0.5]])
    cxy = _table_plane_xy(cam, corners)
    if np.all(np.isfinite(cxy)) and np.all(
        (cxy[:, 0] >= x0) & (cxy[:, 0] <= x1) & (cxy[:, 1] >= y0) & (cxy[:, 1] <= y1)
    ):
        return np.full((H, W), table_value)  # the table fills the view (a convex region)
    vv, uu = np.mgrid[0:H, 0:W]
    xy = _table_plane_xy(cam, np.column_stack([uu.ravel(), vv.ravel()]).astype(float))
    with np.errstate(invalid="ignore"):
        on = (xy[:, 0] >= x0) & (xy[:, 0] <= x1) & (xy[:, 1] >= y0) & (xy[:, 1] <= y1)
    return np.where(on, table_value, floor_value).reshape(H, W)


def _light_value(settings: RenderSettings, normals: np.ndarray) -> np.ndarray:
    light = np.asarray(settings.light_direction, dtype=float)
    light = light / np.linalg.norm(light)
    return settings.ambient + (1 - settings.ambient) * np.maximum(np.asarray(normals) @ light, 0.0)


class CameraRenderer:
    """A simulated camera: intrinsics, an optional fixed pose, and the renderer.

    Args:
        name: ``"overhead"`` or ``"gripper"`` (reads its entry of ``cameras.json``).
        settings: noise, blur and lighting (``cameras.json`` ``rendering`` when None).
        T_world_camera: a fixed pose overriding the file's (the gripper camera has none:
            the cell passes the TCP pose to every ``render``).
    """

    def __init__(
        self, name: str, settings: RenderSettings | None = None, T_world_camera: Mat4 | None = None
    ):
        spec = camera_spec(name)
        self.name = name
        self.K = spec.K
        self.width, self.height = spec.width, spec.height
        self.supersample = spec.supersample
        self.settings = settings or render_settings()
        self.T_world_camera = (
            spec.T_world_camera
            if T_world_camera is None
            else np.asarray(T_world_camera, dtype=float)
        )
        self._bg_cache: dict[bytes, np.ndarray] = {}
        yy, xx = np.mgrid[0 : self.height, 0 : self.width]
        self._xn = (xx - self.width / 2) / (self.width / 2)
        self._yn = (yy - self.height / 2) / (self.height / 2)

    def camera(self, T_world_camera: Mat4 | None = None) -> PinholeCamera:
        """The camera model at ``T_world_camera`` (the fixed pose when None)."""
        T = (
            self.T_world_camera
            if T_world_camera is None
            else np.asarray(T_world_camera, dtype=float)
        )
        if T is None:
            raise InvalidValue(
                f"pose of the {self.name} camera",
                None,
                "this camera has no fixed pose; pass T_world_camera",
            )
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise InvalidValue(
                f"pose of the {self.name} camera", T.tolist(), "must be a finite 4x4 transform"
            )
        return PinholeCamera(self.K.copy(), self.width, self.height, T.copy())

    def render(
        self, objects: Sequence[SceneObject], T_world_camera: Mat4 | None, rng: np.random.Generator
    ) -> CameraImage:
        """Render the objects as seen from ``T_world_camera`` (the fixed pose when None)."""
        cam = self.camera(T_world_camera)
        radiance, _ = self._radiance(objects, cam)
        return CameraImage(self._sensor(radiance, rng), cam, self.name)

    def render_depth(
        self, objects: Sequence[SceneObject], T_world_camera: Mat4 | None = None
    ) -> tuple[CameraImage, np.ndarray]:
        """Noise-free image and the depth map (camera z, m; inf where only the table/floor
        is seen). For training and tests: the run-time pipelines never get depth."""
        cam = self.camera(T_world_camera)
        radiance, depth = self._radiance(objects, cam)
        img = np.clip(np.rint(radiance * 255.0), 0, 255).astype(np.uint8)
        return CameraImage(img, cam, self.name), depth

    # -- internals -------------------------------------------------------------------------

    def _radiance(
        self, objects: Sequence[SceneObject], cam: PinholeCamera
    ) -> tuple[np.ndarray, np.ndarray]:
        st = self.settings
        H, W = self.height, self.width
        key = cam.T_world_camera.tobytes()
        bg = self._bg_cache.get(key)
        if bg is None:
            bg = _background(cam, st)
            if len(self._bg_cache) > 8:
                self._bg_cache.clear()
            self._bg_cache[key] = bg
        radiance = bg.copy()
        depth = np.full((H, W), np.inf)
        tris_uv, tris_z, tris_val, decals = [], [], [], []
        cam_pos = cam.T_world_camera[:3, 3]
        for obj in objects:
            T = np.asarray(obj.T_world_object, dtype=float)
            mesh = obj.mesh
            tri_w = np.asarray(mesh.triangles, dtype=float) @ T[:3, :3].T + T[:3, 3]
            n_w = np.asarray(mesh.face_normals, dtype=float) @ T[:3, :3].T
            front = np.einsum("tk,tk->t", n_w, tri_w.mean(axis=1) - cam_pos) < 0
            if not front.any():
                continue
            if obj.name.startswith(TARGET_PREFIX):
                albedo, occl = st.target_albedo, np.ones(len(tri_w))
            else:
                albedo = st.part_albedo if obj.part is not None else st.fixture_albedo
                occl = (
                    triangle_occlusion(mesh, st.occlusion_rays)
                    if obj.part is not None
                    else np.ones(len(tri_w))
                )
            vals = albedo * occl * _light_value(st, n_w)
            uv, z = cam.project(tri_w.reshape(-1, 3))
            ok = front & np.all(z.reshape(-1, 3) > 1e-3, axis=1)
            tris_uv.append(uv.reshape(-1, 3, 2)[ok])
            tris_z.append(z.reshape(-1, 3)[ok])
            tris_val.append(vals[ok])
            if obj.part is not None:
                for fid in obj.part.fiducials:
                    n = obj.part.faces[fid.face].normal
                    v = (fid.vertices + st.fiducial_lift * n) @ T[:3, :3].T + T[:3, 3]
                    nw = T[:3, :3] @ n
                    if nw @ (v.mean(axis=0) - cam_pos) >= 0:
                        continue
                    duv, dz = cam.project(v)
                    if np.all(dz > 1e-3):
                        decals.append((duv, dz, st.fiducial_albedo * _light_value(st, nw[None])[0]))
        if not tris_uv:
            return radiance, depth
        uv = np.concatenate(tris_uv)
        z = np.concatenate(tris_z)
        vals = np.concatenate(tris_val)
        # Crop: every projected triangle's box, clipped to the image, padded by a pixel.
        r0 = max(math.floor(uv[..., 1].min()) - 1, 0)
        r1 = min(math.ceil(uv[..., 1].max()) + 1, H - 1)
        c0 = max(math.floor(uv[..., 0].min()) - 1, 0)
        c1 = min(math.ceil(uv[..., 0].max()) + 1, W - 1)
        if r1 < r0 or c1 < c0:
            return radiance, depth
        s = self.supersample
        h, w = r1 - r0 + 1, c1 - c0 + 1
        buf = _Buffers(
            r0,
            c0,
            s,
            np.zeros((h * s, w * s)),
            np.repeat(np.repeat(radiance[r0 : r1 + 1, c0 : c1 + 1], s, 0), s, 1),
        )
        _raster_triangles(buf, uv, z, vals)
        if decals:
            duv = np.stack([d[0] for d in decals])
            dz = np.stack([d[1] for d in decals])
            dval = np.array([d[2] for d in decals])
            _raster_triangles(buf, duv, dz, dval)
        radiance[r0 : r1 + 1, c0 : c1 + 1] = buf.value.reshape(h, s, w, s).mean(axis=(1, 3))
        inv = buf.inv_z.reshape(h, s, w, s).max(axis=(1, 3))
        with np.errstate(divide="ignore"):
            depth[r0 : r1 + 1, c0 : c1 + 1] = np.where(
                inv > 0, 1.0 / np.where(inv > 0, inv, 1.0), np.inf
            )
        return radiance, depth

    def _sensor(self, radiance: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        st = self.settings
        gain = 1.0 + st.gain_jitter * rng.uniform(-1.0, 1.0)
        gx, gy = st.gradient_jitter * rng.uniform(-1.0, 1.0, size=2)
        xn, yn = self._xn, self._yn
        field_ = (
            gain * (1.0 + gx * xn + gy * yn) * (1.0 - st.vignetting * 0.5 * (xn * xn + yn * yn))
        )
        img = radiance * field_ * 255.0
        if st.blur_sigma > 0:
            img = ndimage.gaussian_filter(img, st.blur_sigma, mode="nearest")
        if st.noise_sigma > 0:
            img = img + rng.normal(0.0, st.noise_sigma, size=img.shape)
        return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def overhead_camera(settings: RenderSettings | None = None) -> CameraRenderer:
    """The overhead camera of ``cameras.json``."""
    return CameraRenderer("overhead", settings)


def gripper_camera(settings: RenderSettings | None = None) -> CameraRenderer:
    """The gripper-held camera of ``cameras.json`` (the cell passes its pose)."""
    return CameraRenderer("gripper", settings)


def gripper_camera_pose(x: float, y: float, height: float, yaw: float = 0.0) -> Mat4:
    """The gripper camera straight above ``(x, y)`` at ``height`` (m), looking down, its
    image x axis at ``yaw`` (rad) from world x: what the cell's ``take_image("gripper",
    at_xy=...)`` passes."""
    T = np.eye(4)
    T[:3, :3] = look_down_rotation(yaw)
    T[:3, 3] = (x, y, height)
    return T
