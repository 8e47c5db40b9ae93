"""Image segmentation shared by both cameras (Sec. IX): histogram threshold (Otsu) and
connected component labelling (``scipy.ndimage.label``), with per-component area, centroid
and bounding box. Pure functions over numpy arrays; rows are v, columns u."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from iras.sensing.tolerances import MIN_CONTRAST

#: 8-connectivity for objects, 4-connectivity for the background inside them.
EIGHT = np.ones((3, 3), dtype=bool)
FOUR = ndimage.generate_binary_structure(2, 1)


def otsu_threshold(pixels: np.ndarray) -> int:
    """The histogram-derived threshold: Otsu's (the grey level t maximizing the
    between-class variance of {<= t} and {> t}) over the levels at and above the
    histogram's mode, the table, which fills most of either camera's view. Restricting to
    that part keeps the dark floor beyond the table (overhead camera), the fiducials and
    the holes out of the decision: the threshold separates table from parts. It is at least
    :data:`~iras.sensing.tolerances.MIN_CONTRAST` above the mode."""
    hist = np.bincount(np.asarray(pixels, dtype=np.uint8).ravel(), minlength=256).astype(float)
    mode = int(np.argmax(hist))
    hist[:mode] = 0.0
    p = hist / hist.sum()
    omega = np.cumsum(p)
    mu = np.cumsum(p * np.arange(256))
    mu_t = mu[-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        sigma_b = (mu_t * omega - mu) ** 2 / (omega * (1.0 - omega))
    sigma_b[~np.isfinite(sigma_b)] = -1.0
    # An image of the bare table has nothing to separate: never threshold inside its noise.
    return max(int(np.argmax(sigma_b)), mode + MIN_CONTRAST)


@dataclass(frozen=True)
class Component:
    """One connected component of a binary image.

    Attributes:
        label: its label in the label image.
        area: pixel count.
        centroid: (u, v) mean pixel position.
        bbox: (row0, row1, col0, col1), half-open.
        touches_border: whether it reaches the image border.
        seed: (row, col) of one of its pixels.
    """

    label: int
    area: int
    centroid: tuple[float, float]
    bbox: tuple[int, int, int, int]
    touches_border: bool
    seed: tuple[int, int] = (0, 0)


def label_components(
    mask: np.ndarray, min_area: int = 1, step: int = 1
) -> tuple[np.ndarray, list[Component]]:
    """Label the 8-connected components of ``mask``; return the label image and the
    components of at least ``min_area`` (full-resolution) pixels, largest first.

    ``step`` > 1: ``mask`` is the image subsampled by ``step`` (``image[::step, ::step]``);
    areas, centroids, boxes and seeds are given in full-resolution pixels.
    """
    labels, n = ndimage.label(mask, structure=EIGHT)
    if n == 0:
        return labels, []
    H, W = mask.shape
    out = []
    for i, sl in enumerate(ndimage.find_objects(labels), start=1):
        if sl is None:
            continue
        r0, r1, c0, c1 = sl[0].start, sl[0].stop, sl[1].start, sl[1].stop
        sub = labels[sl] == i
        area = int(np.count_nonzero(sub))
        if area * step * step < min_area:
            continue
        rr, cc = np.nonzero(sub)
        k = step
        out.append(
            Component(
                i,
                area * k * k,
                (k * (float(cc.mean()) + c0), k * (float(rr.mean()) + r0)),
                (k * r0, k * r1, k * c0, k * c1),
                r0 == 0 or c0 == 0 or r1 == H or c1 == W,
                (k * (int(rr[0]) + r0), k * (int(cc[0]) + c0)),
            )
        )
    out.sort(key=lambda c: -c.area)
    return labels, out
