"""Overlays for ``iras vision show`` (Fig. 16): what the pipelines found, drawn on their
images in colour. Plain numpy on an RGB copy; coordinates are (u, v) pixels."""

from __future__ import annotations

import numpy as np

from iras.sensing.gripper import GripperObservation

RED, GREEN, BLUE, YELLOW, CYAN, MAGENTA = (
    (255, 40, 40),
    (40, 220, 40),
    (60, 120, 255),
    (255, 220, 0),
    (0, 220, 220),
    (230, 60, 230),
)


def to_rgb(pixels: np.ndarray) -> np.ndarray:
    """An RGB copy ``(H, W, 3)`` of a grey image."""
    return np.repeat(np.asarray(pixels, dtype=np.uint8)[:, :, None], 3, axis=2).copy()


def line(
    img: np.ndarray, p: tuple[float, float], q: tuple[float, float], colour, width: int = 1
) -> None:
    """Draw the segment p–q."""
    n = int(max(abs(q[0] - p[0]), abs(q[1] - p[1])) * 2) + 2
    t = np.linspace(0.0, 1.0, n)
    u = np.rint(p[0] + t * (q[0] - p[0])).astype(int)
    v = np.rint(p[1] + t * (q[1] - p[1])).astype(int)
    H, W = img.shape[:2]
    r = width // 2
    for du in range(-r, r + 1):
        for dv in range(-r, r + 1):
            uu, vv = u + du, v + dv
            ok = (uu >= 0) & (uu < W) & (vv >= 0) & (vv < H)
            img[vv[ok], uu[ok]] = colour


def cross(img: np.ndarray, c: tuple[float, float], size: float, colour, width: int = 1) -> None:
    """Draw a + at c."""
    line(img, (c[0] - size, c[1]), (c[0] + size, c[1]), colour, width)
    line(img, (c[0], c[1] - size), (c[0], c[1] + size), colour, width)


def polyline(img: np.ndarray, pts: np.ndarray, colour, closed: bool = True, width: int = 1) -> None:
    """Draw a polyline."""
    P = np.asarray(pts, dtype=float)
    m = len(P) if closed else len(P) - 1
    for k in range(m):
        line(img, tuple(P[k]), tuple(P[(k + 1) % len(P)]), colour, width)


def draw_gripper(pixels: np.ndarray, obs: GripperObservation, pose=None) -> np.ndarray:
    """The gripper image with the boundary (green), fitted edges and corners (red), the
    bisector searches (yellow), the fiducial (magenta), holes (blue) and the principal axes
    (cyan), as Fig. 16(c). With the ``pose`` fitted to ``obs``
    (:class:`~iras.sensing.exemplars.PoseEstimate`), the fiducial is the mark the fit took
    for it and the holes the other marks; else the nearest corner-bisector hit."""
    img = to_rgb(pixels)
    if obs.component is None:
        return img
    if len(obs.contour):
        polyline(img, obs.contour, GREEN)
    if obs.axes is not None:
        dirs, half = obs.axes
        c = np.array(obs.centroid)
        for d, h in zip(dirs, half, strict=True):
            line(img, tuple(c - h * d), tuple(c + h * d), CYAN)
    for _k, start, end in obs.bisector_hits:
        line(img, start, end, YELLOW)
    if obs.polygon is not None:
        polyline(img, obs.polygon.corners, RED)
        for k, p in enumerate(obs.polygon.corners):
            at_fid = pose is None and k == obs.fiducial_corner
            cross(img, tuple(p), 6, MAGENTA if at_fid else RED, 3)
    fid_uv, holes_uv = obs.fiducial_uv, obs.holes_uv
    k = getattr(pose, "fiducial_mark", -1)
    if 0 <= k < len(obs.marks_uv):
        fid_uv = obs.marks_uv[k]
        holes_uv = [uv for j, uv in enumerate(obs.marks_uv) if j != k]
    if fid_uv is not None:
        cross(img, fid_uv, 5, MAGENTA, 2)
    for h in holes_uv:
        cross(img, h, 8, BLUE, 2)
    return img


def draw_overhead(pixels: np.ndarray, blobs) -> np.ndarray:
    """The overhead image with each blob's centroid as a cross (red; yellow when the blob is
    too large for one part), as Fig. 16(a)."""
    img = to_rgb(pixels)
    for b in blobs:
        cross(img, b.uv, 7, YELLOW if b.overlap else RED, 1)
    return img
