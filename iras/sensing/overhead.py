"""The overhead-camera pipeline (Sec. IX): threshold, connected components, centroids, and
their world x, y by the inverse perspective transform of the two-plane calibration.

The overhead image is too coarse to tell the parts apart; it says where there are objects
(to a few millimetres, which is what putting the gripper camera above them needs).
A blob touching the image border is partly out of view; a blob larger than any single part
can make (trained overhead areas, :data:`~iras.sensing.tolerances.OVERHEAD_OVERLAP_FACTOR`)
is flagged as overlapping parts.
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
        overlap: larger than one part can be.
    """

    uv: tuple[float, float]
    xy: tuple[float, float]
    area: int
    bbox: tuple[int, int, int, int]
    touches_border: bool
    overlap: bool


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
    _, comps = label_components(coarse > t, MIN_BLOB_PX_OVERHEAD, OVERHEAD_STEP)
    if not comps:
        return t, []
    uv = np.array([c.centroid for c in comps])
    xy = calibration.to_plane(uv, plane_z)
    limit = None if max_part_area is None else OVERHEAD_OVERLAP_FACTOR * max_part_area
    blobs = [
        Blob(
            (float(u), float(v)),
            (float(x), float(y)),
            c.area,
            c.bbox,
            c.touches_border,
            bool(limit is not None and c.area > limit),
        )
        for c, (u, v), (x, y) in zip(comps, uv, xy, strict=True)
    ]
    return t, blobs
