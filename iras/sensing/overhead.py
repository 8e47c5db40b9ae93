"""The overhead-camera pipeline (Sec. IX): threshold, connected components, centroids, and
their world x, y by the inverse perspective transform of the two-plane calibration.

The overhead image is too coarse to tell the parts apart; it says where there are objects
(to a few millimetres, which is what putting the gripper camera above them needs).
A blob touching the image border is partly out of view; a blob larger than any single part
can make (trained overhead areas, :data:`~iras.sensing.tolerances.OVERHEAD_OVERLAP_FACTOR`)
is flagged as possibly several parts (touching, lying on each other, or merely closer than
the overhead camera resolves): a region for the gripper camera to look at. Each blob also
carries its principal axis (the table points at the ends of its equivalent rod), where the
gripper camera looks when a view from above the centroid shows the parts merged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from iras.sensing.calibration import TwoPlaneCalibration
from iras.sensing.image import label_components, otsu_threshold
from iras.sensing.tolerances import (
    MIN_BLOB_PX_OVERHEAD,
    OVERHEAD_OVERLAP_FACTOR,
    OVERHEAD_PLANE_Z,
    OVERHEAD_STEP,
)


@dataclass(frozen=True)
class Blob:
    """One object seen by the overhead camera.

    Attributes:
        uv: centroid (pixels).
        xy: world x, y of the centroid's ray on the plane z = ``OVERHEAD_PLANE_Z`` (m).
        area: pixels.
        bbox: (row0, row1, col0, col1).
        touches_border: partly out of the image.
        overlap: larger than one part can be (possibly several parts).
        ends_xy: world x, y (same plane as ``xy``) of the two ends of the blob's principal
            axis: the centroid ± the half length of the rod with the blob's second moment
            along its major axis (``sqrt(3 λ_max)``); None when not computed
            (:meth:`along_axis` then gives ``xy``).
    """

    uv: tuple[float, float]
    xy: tuple[float, float]
    area: int
    bbox: tuple[int, int, int, int]
    touches_border: bool
    overlap: bool
    ends_xy: tuple[tuple[float, float], tuple[float, float]] | None = None

    def along_axis(self, f: float) -> tuple[float, float]:
        """The table point a fraction ``f`` of the way from the centroid to the first end of
        the principal axis (``f`` < 0: towards the other end)."""
        if self.ends_xy is None:
            return self.xy
        end = self.ends_xy[0] if f >= 0 else self.ends_xy[1]
        a = abs(f)
        return (
            self.xy[0] + a * (end[0] - self.xy[0]),
            self.xy[1] + a * (end[1] - self.xy[1]),
        )


def principal_ends(labels: np.ndarray, comp, step: int) -> np.ndarray:
    """Image points ``(2, 2)`` (u, v) at the two ends of a component's principal axis:
    centroid ± ``sqrt(3 λ_max)`` along the major eigenvector of its pixel covariance
    (``labels`` is the label image at every ``step``-th pixel)."""
    r0, r1, c0, c1 = (b // step for b in comp.bbox)
    rr, cc = np.nonzero(labels[r0:r1, c0:c1] == comp.label)
    if len(rr) < 3:
        return np.array([comp.centroid, comp.centroid], dtype=float)
    pts = step * np.vstack([cc + c0, rr + r0]).astype(float)
    w, V = np.linalg.eigh(np.cov(pts))
    d = V[:, 1] * np.sqrt(3.0 * max(float(w[1]), 0.0))
    c = np.asarray(comp.centroid, dtype=float)
    return np.array([c + d, c - d])


def analyse_overhead_image(
    pixels: np.ndarray,
    calibration: TwoPlaneCalibration,
    max_part_area: float | None = None,
    plane_z: float = OVERHEAD_PLANE_Z,
) -> tuple[int, list[Blob]]:
    """Blobs of the overhead image, largest first, and the threshold used.

    Args:
        pixels: the overhead image (uint8).
        calibration: the two-plane calibration.
        max_part_area: the largest overhead area of one part (px); blobs larger than
            ``OVERHEAD_OVERLAP_FACTOR`` times it are flagged ``overlap`` (no flag when None).
        plane_z: height for the inverse perspective transform (m).
    """
    coarse = pixels[::OVERHEAD_STEP, ::OVERHEAD_STEP]
    t = otsu_threshold(coarse)
    labels, comps = label_components(coarse > t, MIN_BLOB_PX_OVERHEAD, OVERHEAD_STEP)
    if not comps:
        return t, []
    uv = np.array([c.centroid for c in comps])
    xy = calibration.to_plane(uv, plane_z)
    ends = calibration.to_plane(
        np.vstack([principal_ends(labels, c, OVERHEAD_STEP) for c in comps]), plane_z
    ).reshape(len(comps), 2, -1)
    limit = None if max_part_area is None else OVERHEAD_OVERLAP_FACTOR * max_part_area
    blobs = [
        Blob(
            (float(u), float(v)),
            (float(x), float(y)),
            c.area,
            c.bbox,
            c.touches_border,
            bool(limit is not None and c.area > limit),
            (
                (float(e[0, 0]), float(e[0, 1])),
                (float(e[1, 0]), float(e[1, 1])),
            ),
        )
        for c, (u, v), (x, y), e in zip(comps, uv, xy, ends, strict=True)
    ]
    return t, blobs
