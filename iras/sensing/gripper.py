"""The gripper-camera pipeline (Sec. IX): segmentation, features, corners, fiducial.

From one image of the gripper-held camera (straight above a part, image plane parallel to
the table): Otsu threshold and 8-connected labelling (:mod:`iras.sensing.image`); the
component under the image centre (the largest when none is) is the part; its outer contour
(:func:`~iras.sensing.contour.outer_contour`), split into straight edges fitted by
regression, with the corners at their intersections; the paper's features — perimeter,
area, number of corners, number of holes, location of the fiducial mark — where the
fiducial is found by searching along the inward bisector of each convex corner; the holes
are the other dark marks inside the outline (which mark is the fiducial the pose fit checks
against the class's template: a part with holes near its corners, ``block6``, has bisectors
that meet holes, and a fiducial that need not sit at a corner). Everything is in pixels
here; :mod:`iras.sensing.exemplars` classifies and turns it into a world pose.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from iras.sensing.contour import (
    Polygon,
    outer_contour,
    polygon_area,
    polyline_length,
    split_segments,
)
from iras.sensing.image import EIGHT, FOUR, Component, label_components, otsu_threshold
from iras.sensing.tolerances import (
    FIDUCIAL_SEARCH_FRACTION,
    MIN_BLOB_PX_GRIPPER,
    MIN_DARK_REGION_PX,
    MIN_NEIGHBOUR_PX,
    NEAR_PX,
    SEGMENT_STEP,
)


@dataclass(frozen=True)
class GripperObservation:
    """What the gripper-camera pipeline extracts from one image (pixels).

    Attributes:
        threshold: the Otsu grey level.
        component: the part's component (None: nothing in view).
        n_components: components of at least the minimum size in the image.
        contour: outer contour ``(N, 2)`` (u, v).
        polygon: straight edges and corners (None when the outline has no straight edges).
        area: area inside the contour (px²).
        perimeter: length of the fitted polygon (px); of the contour when there is no
            polygon. (The paper counts border pixels; the polygon's length does not grow
            with the raggedness that noise gives the contour.)
        n_corners: corners of the polygon.
        n_holes: dark marks other than one fiducial (``n_marks - 1``, at least 0).
        fiducial_corner: index of the polygon corner whose bisector meets the fiducial
            (the paper's "location of the fiducial mark"), None when none does.
        fiducial_uv: centroid of the fiducial mark (px).
        n_fiducials: dark marks met along the corner bisectors (1 for one part).
        crowded: another object comes within :data:`~iras.sensing.tolerances.NEAR_PX` of
            the component, too close for its boundary to be measured.
        n_marks: dark regions inside the component (fiducials, holes and anything else; one
            part in a stable pose shows its fiducial and its holes, nothing more).
        centroid: centroid of the filled component (u, v).
        axes: principal axes ``(2, 2)`` (rows: unit vectors, major first) and their half
            lengths ``(2,)`` (px).
        bisector_hits: (corner index, start uv, hit uv) of every bisector search, for drawing.
        holes_uv: centroids of the marks other than the nearest bisector hit (drawing).
        marks_uv: centroids of every dark mark inside the component (u, v), for the pose
            fit, which matches them to the template's fiducial and holes.
    """

    threshold: int
    component: Component | None
    n_components: int = 0
    contour: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)), repr=False)
    polygon: Polygon | None = field(default=None, repr=False)
    area: float = 0.0
    perimeter: float = 0.0
    n_corners: int = 0
    n_holes: int = 0
    fiducial_corner: int | None = None
    fiducial_uv: tuple[float, float] | None = None
    n_fiducials: int = 0
    n_marks: int = 0
    crowded: bool = False
    centroid: tuple[float, float] = (0.0, 0.0)
    axes: tuple[np.ndarray, np.ndarray] | None = field(default=None, repr=False)
    bisector_hits: tuple = field(default=(), repr=False)
    holes_uv: tuple = ()
    marks_uv: tuple = ()

    @property
    def features(self) -> np.ndarray:
        """The 4-D feature vector: area, perimeter, corners, holes."""
        return np.array([self.area, self.perimeter, float(self.n_corners), float(self.n_holes)])


def _pick_component(
    comps: list[Component], labels: np.ndarray, centre: tuple[int, int]
) -> Component:
    lab = labels[centre[1] // SEGMENT_STEP, centre[0] // SEGMENT_STEP]
    for c in comps:
        if c.label == lab:
            return c
    return comps[0]


@dataclass(frozen=True)
class Segmentation:
    """The thresholded, labelled gripper image."""

    threshold: int
    labels: np.ndarray = field(repr=False)
    components: list[Component] = field(default_factory=list)


def segment(pixels: np.ndarray) -> Segmentation:
    """Otsu threshold and 8-connected components of at least ``MIN_BLOB_PX_GRIPPER``, on
    the image subsampled by :data:`SEGMENT_STEP` (the components are big; each is analysed
    at full resolution afterwards)."""
    coarse = pixels[::SEGMENT_STEP, ::SEGMENT_STEP]
    t = otsu_threshold(coarse)
    labels, comps = label_components(coarse > t, MIN_BLOB_PX_GRIPPER, SEGMENT_STEP)
    return Segmentation(t, labels, comps)


def analyse_gripper_image(
    pixels: np.ndarray, seg: Segmentation | None = None, component: Component | None = None
) -> GripperObservation:
    """Run the gripper-camera pipeline on a grey image ``(H, W)`` uint8.

    Args:
        pixels: the image.
        seg: its segmentation (computed when None).
        component: the component to analyse; None: the one under the image centre, else
            the largest (the paper's choice: the camera is put above the part).
    """
    H, W = pixels.shape
    seg = seg or segment(pixels)
    t, labels, comps = seg.threshold, seg.labels, seg.components
    if not comps:
        return GripperObservation(t, None)
    comp = component or _pick_component(comps, labels, (W // 2, H // 2))
    r0, r1, c0, c1 = comp.bbox
    # Work at full resolution in the component's box, padded by 2 px beyond the subsampling.
    pad = SEGMENT_STEP + 2
    pr0, pr1, pc0, pc1 = max(r0 - pad, 0), min(r1 + pad, H), max(c0 - pad, 0), min(c1 + pad, W)
    lab_box, n_box = ndimage.label(pixels[pr0:pr1, pc0:pc1] > t, structure=EIGHT)
    own = lab_box[comp.seed[0] - pr0, comp.seed[1] - pc0]
    sub = lab_box == own
    # Another object closer than NEAR_PX: its light spills into this one's boundary.
    # (Specks of a few pixels along a dim edge of this object are not objects.)
    box_sizes = np.bincount(lab_box.ravel(), minlength=n_box + 1)
    others = (lab_box > 0) & ~sub & (box_sizes[lab_box] >= MIN_NEIGHBOUR_PX)
    crowded = bool(others.any()) and bool(
        (ndimage.binary_dilation(sub, iterations=NEAR_PX) & others).any()
    )
    # Background inside the component (4-connected regions of the box's background that do
    # not reach the box border): its holes and fiducial marks. Filling them gives the
    # filled component.
    dark_sub, n_dark = ndimage.label(~sub, structure=FOUR)
    border = np.unique(np.concatenate([dark_sub[0], dark_sub[-1], dark_sub[:, 0], dark_sub[:, -1]]))
    interior = np.ones(n_dark + 1, dtype=bool)
    interior[border] = False
    interior[0] = False
    dark_sub = np.where(interior[dark_sub], dark_sub, 0)
    filled_sub = sub | (dark_sub > 0)
    grey_sub = pixels[pr0:pr1, pc0:pc1]
    contour = outer_contour(grey_sub, filled_sub, t + 0.5) + np.array([pc0, pr0], dtype=float)
    area = abs(polygon_area(contour))
    perimeter = polyline_length(contour)
    rr, cc = np.nonzero(filled_sub)
    centroid = np.array([cc.mean() + pc0, rr.mean() + pr0])
    cov = np.cov(np.vstack([cc + pc0, rr + pr0]))
    w, V = np.linalg.eigh(cov)
    axes_dirs = np.array([V[:, 1], V[:, 0]])
    half = np.sqrt(3.0 * np.maximum(w[::-1], 0.0))
    if n_dark:
        sizes = np.bincount(dark_sub.ravel(), minlength=n_dark + 1)
        dark_sub[sizes[dark_sub] < MIN_DARK_REGION_PX] = 0
        n_dark = int(np.count_nonzero(sizes[1:][interior[1:]] >= MIN_DARK_REGION_PX))

    def dark_at(uv: np.ndarray) -> np.ndarray:
        j = np.clip(np.rint(uv[:, 0] - pc0).astype(int), 0, dark_sub.shape[1] - 1)
        i = np.clip(np.rint(uv[:, 1] - pr0).astype(int), 0, dark_sub.shape[0] - 1)
        return dark_sub[i, j]

    poly = split_segments(contour)
    fid_corner = fid_uv = None
    hits = []
    fid_labels: set[int] = set()
    best = None
    if poly is not None and n_dark:
        n = len(poly.corners)
        for k in range(n):
            if not poly.convex[k]:
                continue
            cpt = poly.corners[k]
            bis = -poly.lines[k - 1].direction + poly.lines[k].direction
            nb = np.linalg.norm(bis)
            if nb < 1e-9:
                continue
            bis = bis / nb
            if np.dot(centroid - cpt, bis) < 0:
                bis = -bis
            reach = FIDUCIAL_SEARCH_FRACTION * np.linalg.norm(centroid - cpt)
            ts = np.arange(1.0, reach, 0.5)
            samples = cpt + ts[:, None] * bis
            lab = dark_at(samples)
            hit = np.flatnonzero(lab > 0)
            if len(hit):
                h = hit[0]
                hits.append((k, tuple(cpt), tuple(samples[h])))
                fid_labels.add(int(lab[h]))
                if best is None or ts[h] < best[0]:
                    best = (ts[h], k, int(lab[h]))
            else:
                hits.append((k, tuple(cpt), tuple(samples[-1]) if len(samples) else tuple(cpt)))
        if best is not None:
            fid_corner = best[1]
    # Marks: every dark region inside the component (fiducial and holes); the holes are
    # the marks other than the fiducial. Which mark is the fiducial the pose fit decides
    # (the exemplar's template knows where its fiducial and holes are); here the nearest
    # bisector hit stands for it (holes near corners meet bisectors too).
    marks_uv = []
    mark_labels = []
    if n_dark:
        ii, jj = np.nonzero(dark_sub)
        lab_ij = dark_sub[ii, jj]
        cnt = np.bincount(lab_ij, minlength=len(sizes))
        sum_i = np.bincount(lab_ij, weights=ii, minlength=len(sizes))
        sum_j = np.bincount(lab_ij, weights=jj, minlength=len(sizes))
        for lab in np.flatnonzero(cnt):
            uv = (float(sum_j[lab] / cnt[lab] + pc0), float(sum_i[lab] / cnt[lab] + pr0))
            mark_labels.append(int(lab))
            marks_uv.append(uv)
            if best is not None and lab == best[2]:
                fid_uv = uv
    fid_label = best[2] if best is not None else None
    holes_uv = [uv for lab, uv in zip(mark_labels, marks_uv, strict=True) if lab != fid_label]
    return GripperObservation(
        threshold=t,
        component=comp,
        n_components=len(comps),
        contour=contour,
        polygon=poly,
        area=area,
        perimeter=perimeter
        if poly is None
        else float(np.linalg.norm(np.roll(poly.corners, -1, axis=0) - poly.corners, axis=1).sum()),
        n_corners=0 if poly is None else len(poly.corners),
        n_holes=max(len(marks_uv) - 1, 0),
        fiducial_corner=fid_corner,
        fiducial_uv=fid_uv,
        n_fiducials=len(fid_labels),
        n_marks=int(n_dark),
        crowded=crowded,
        centroid=(float(centroid[0]), float(centroid[1])),
        axes=(axes_dirs, half),
        bisector_hits=tuple(hits),
        holes_uv=tuple(holes_uv),
        marks_uv=tuple(marks_uv),
    )
