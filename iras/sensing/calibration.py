"""Two-plane calibration of the overhead camera (Martins, Birk & Kelly 1981; the paper's [24])
and the inverse perspective transform.

The camera sees a grid of markers on each of two horizontal planes at known heights z1, z2.
For each plane a projective map (homography, fitted by the normalized DLT in numpy) takes
image (u, v) to the plane's (x, y); it is exact for a pinhole camera without distortion,
where Martins et al. also used low-order polynomial interpolation. A pixel's ray is the line
through its two plane points; the inverse perspective transform intersects it with the
plane of any height z. No intrinsics or pose are needed: that is the point of the method.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from iras.errors import IrasError
from iras.files import write_atomic
from iras.sensing.image import label_components, otsu_threshold


class CalibrationError(IrasError):
    """The calibration images do not show the expected targets."""

    exit_code = 1


def fit_homography(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """The 3x3 ``H`` with ``dst ~ H [src, 1]`` in the least-squares (normalized DLT) sense.

    Args:
        src, dst: corresponding points ``(N, 2)``, N >= 4.
    """
    src, dst = np.asarray(src, dtype=float), np.asarray(dst, dtype=float)

    def normalizer(p):
        c = p.mean(axis=0)
        s = np.sqrt(2) / max(np.linalg.norm(p - c, axis=1).mean(), 1e-12)
        return np.array([[s, 0, -s * c[0]], [0, s, -s * c[1]], [0, 0, 1.0]])

    Ts, Td = normalizer(src), normalizer(dst)
    a = (np.column_stack([src, np.ones(len(src))]) @ Ts.T)[:, :2]
    b = (np.column_stack([dst, np.ones(len(dst))]) @ Td.T)[:, :2]
    rows = []
    for (x, y), (u, v) in zip(a, b, strict=True):
        rows.append([-x, -y, -1, 0, 0, 0, u * x, u * y, u])
        rows.append([0, 0, 0, -x, -y, -1, v * x, v * y, v])
    _, _, Vt = np.linalg.svd(np.asarray(rows))
    Hn = Vt[-1].reshape(3, 3)
    H = np.linalg.inv(Td) @ Hn @ Ts
    return H / H[2, 2]


def apply_homography(H: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """``H`` applied to points ``(N, 2)``."""
    p = np.column_stack([np.atleast_2d(pts), np.ones(len(np.atleast_2d(pts)))]) @ H.T
    return p[:, :2] / p[:, 2:3]


@dataclass(frozen=True)
class TwoPlaneCalibration:
    """The overhead camera's calibration: image → plane maps for two heights.

    Attributes:
        z1, z2: plane heights (m).
        H1, H2: homographies image (u, v) → plane (x, y) (m) of the two planes.
        rms_px: RMS reprojection residual of the markers (pixels), per plane.
    """

    z1: float
    z2: float
    H1: np.ndarray
    H2: np.ndarray
    rms_px: tuple[float, float] = (0.0, 0.0)

    def rays(self, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Points of the pixels' rays on the two planes, ``(N, 3)`` each."""
        uv = np.atleast_2d(np.asarray(uv, dtype=float))
        p1 = apply_homography(self.H1, uv)
        p2 = apply_homography(self.H2, uv)
        n = len(uv)
        return (
            np.column_stack([p1, np.full(n, self.z1)]),
            np.column_stack([p2, np.full(n, self.z2)]),
        )

    def to_plane(self, uv: np.ndarray, z: float | np.ndarray = 0.0) -> np.ndarray:
        """The inverse perspective transform: world (x, y) ``(N, 2)`` where the rays of
        pixels ``uv`` meet the plane(s) at height ``z`` (m)."""
        a, b = self.rays(uv)
        s = (np.broadcast_to(np.asarray(z, dtype=float), (len(a),)) - self.z1) / (self.z2 - self.z1)
        return (a + s[:, None] * (b - a))[:, :2]

    def to_dict(self) -> dict:
        """JSON-ready form."""
        return {
            "format": "iras-two-plane-calibration/1",
            "z1": self.z1,
            "z2": self.z2,
            "H1": self.H1.tolist(),
            "H2": self.H2.tolist(),
            "rms_px": list(self.rms_px),
        }

    @classmethod
    def from_dict(cls, d: dict) -> TwoPlaneCalibration:
        """Inverse of :meth:`to_dict`."""
        return cls(
            float(d["z1"]),
            float(d["z2"]),
            np.array(d["H1"], dtype=float),
            np.array(d["H2"], dtype=float),
            tuple(d.get("rms_px", (0.0, 0.0))),
        )

    def save(self, path: str | Path) -> None:
        """Write as JSON."""
        write_atomic(path, json.dumps(self.to_dict(), indent=1) + "\n")

    @classmethod
    def load(cls, path: str | Path) -> TwoPlaneCalibration:
        """Read what :meth:`save` wrote."""
        return cls.from_dict(json.loads(Path(path).read_text(encoding="utf-8")))


def marker_centroids(pixels: np.ndarray, min_area: int = 8) -> np.ndarray:
    """Centroids (u, v) ``(N, 2)`` of the bright markers of a calibration image
    (grey-weighted above the Otsu threshold, for sub-pixel precision)."""
    t = otsu_threshold(pixels)
    labels, comps = label_components(pixels > t, min_area)
    out = []
    g = pixels.astype(float) - t
    for c in comps:
        r0, r1, c0, c1 = c.bbox
        sub = labels[r0:r1, c0:c1] == c.label
        w = np.where(sub, g[r0:r1, c0:c1], 0.0)
        rr, cc = np.mgrid[r0:r1, c0:c1]
        out.append(((w * cc).sum() / w.sum(), (w * rr).sum() / w.sum()))
    return np.array(out)


def match_to_grid(detected_uv: np.ndarray, predicted_uv: np.ndarray, max_px: float) -> np.ndarray:
    """Index of the detection nearest each predicted marker position.

    Raises:
        CalibrationError: a marker has no detection within ``max_px``, or two share one.
    """
    d = np.linalg.norm(predicted_uv[:, None, :] - detected_uv[None, :, :], axis=2)
    idx = np.argmin(d, axis=1)
    if np.any(d[np.arange(len(idx)), idx] > max_px):
        k = int(np.argmax(d[np.arange(len(idx)), idx]))
        raise CalibrationError(
            f"calibration marker {k} not found within {max_px:.0f} px of where the nominal camera puts it"
        )
    if len(set(idx.tolist())) != len(idx):
        raise CalibrationError("two calibration markers matched one detected blob")
    return idx


def calibrate_two_plane(
    views: list[tuple[float, np.ndarray, np.ndarray, np.ndarray]], max_px: float = 15.0
) -> TwoPlaneCalibration:
    """Fit the two-plane calibration.

    Args:
        views: two entries ``(z, pixels, marker_xy, predicted_uv)``: the plane height (m),
            the image of its markers, the markers' world (x, y) ``(N, 2)`` and where a
            nominal (uncalibrated) camera model puts them ``(N, 2)``, used only to match
            detections to markers.
        max_px: how far a detection may be from its nominal position.
    """
    if len(views) != 2:
        raise CalibrationError(f"two-plane calibration needs two planes, got {len(views)}")
    Hs, rms, zs = [], [], []
    for z, pixels, xy, pred in views:
        det = marker_centroids(pixels)
        if len(det) < len(xy):
            raise CalibrationError(f"plane z={z}: {len(det)} markers seen, {len(xy)} expected")
        uv = det[match_to_grid(det, np.asarray(pred), max_px)]
        H = fit_homography(uv, xy)
        back = apply_homography(np.linalg.inv(H), xy)
        rms.append(float(np.sqrt(np.mean(np.sum((back - uv) ** 2, axis=1)))))
        Hs.append(H)
        zs.append(float(z))
    return TwoPlaneCalibration(zs[0], zs[1], Hs[0], Hs[1], (rms[0], rms[1]))
