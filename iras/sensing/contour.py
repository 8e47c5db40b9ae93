"""The bounding contour of a component and its straight segments (Sec. IX).

- :func:`outer_contour`: the sub-pixel outer boundary, by marching squares on the grey levels
  of the boundary ring (the iso-line at the threshold between each object pixel and its
  background neighbour), as one closed polyline.
- :func:`split_segments`: the contour split into straight segments at the peaks of its
  differential chain code (the turning angle along the contour), each fitted
  by linear regression (total least squares: the principal direction of its points, which
  also takes vertical edges, where ``y = a + b x`` cannot), and the corners at the
  intersections of consecutive lines.

Coordinates are (u, v) pixels: u along columns, v along rows, pixel centres at integers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from iras.sensing.tolerances import (
    CORNER_SPAN_PX,
    CORNER_TURN,
    FIT_TRIM_PX,
    MERGE_ANGLE,
    MIN_EDGE_PX,
)

# Cell corners: TL=(0,0) bit 1, TR=(1,0) bit 2, BR=(1,1) bit 4, BL=(0,1) bit 8 (x=u, y=v).
_CORNER_XY = {1: (0.0, 0.0), 2: (1.0, 0.0), 4: (1.0, 1.0), 8: (0.0, 1.0)}
_EDGE_MID = {"T": (0.5, 0.0), "R": (1.0, 0.5), "B": (0.5, 1.0), "L": (0.0, 0.5)}
# Which edges separate an inside corner set: edges whose two corners differ.
_EDGE_CORNERS = {"T": (1, 2), "R": (2, 4), "B": (8, 4), "L": (1, 8)}


def _case_table() -> dict[int, list[tuple[str, str]]]:
    """Directed segments (from edge, to edge) per marching-squares case, inside on one side.

    Saddles (5, 10) keep the two inside corners apart.
    """
    table: dict[int, list[tuple[str, str]]] = {}
    for case in range(1, 15):
        inside = [b for b in (1, 2, 4, 8) if case & b]
        crossed = [e for e, (a, b) in _EDGE_CORNERS.items() if bool(case & a) != bool(case & b)]
        if case in (5, 10):
            pairs = []
            for b in inside:
                es = [e for e in crossed if b in _EDGE_CORNERS[e]]
                pairs.append((es, b))
        else:
            pairs = [(crossed, inside[0])]
        segs = []
        for (e1, e2), corner in pairs:
            p, q = np.array(_EDGE_MID[e1]), np.array(_EDGE_MID[e2])
            c = np.array(_CORNER_XY[corner])
            d, w = q - p, c - p
            if d[0] * w[1] - d[1] * w[0] < 0:
                e1, e2 = e2, e1
            segs.append((e1, e2))
        table[case] = segs
    return table


_CASES = _case_table()


def outer_contour(grey: np.ndarray, filled: np.ndarray, level: float) -> np.ndarray:
    """The outer boundary of the filled component ``filled`` (bool, same shape as ``grey``),
    at grey ``level``, as a closed polyline ``(N, 2)`` of (u, v), counter-clockwise in the
    image as displayed (v down), first point not repeated.

    Only the grey values of the ring around the boundary are used: inside it everything
    counts as object, outside it as background, so interior marks and other objects do not
    produce contours.
    """
    rows = np.flatnonzero(filled.any(axis=1))
    cols = np.flatnonzero(filled.any(axis=0))
    r0, r1 = max(rows[0] - 2, 0), min(rows[-1] + 3, grey.shape[0])
    c0, c1 = max(cols[0] - 2, 0), min(cols[-1] + 3, grey.shape[1])
    fm = filled[r0:r1, c0:c1]
    g = grey[r0:r1, c0:c1].astype(float)
    # Clamp so that the binary pattern at ``level`` is exactly the filled component's: its
    # interior marks count as object, other objects as background; the grey values of the
    # boundary pixels and their outside neighbours are kept for sub-pixel interpolation.
    eps = 1e-3
    f = np.where(fm, np.maximum(g, level + eps), np.minimum(g, level - eps))
    f = np.pad(f, 1, constant_values=min(0.0, level - 1))
    pts = _march(f, level)
    return pts + np.array([c0 - 1, r0 - 1], dtype=float)


def _march(f: np.ndarray, level: float) -> np.ndarray:
    H, W = f.shape
    b = f > level
    case = (b[:-1, :-1] * 1 + b[:-1, 1:] * 2 + b[1:, 1:] * 4 + b[1:, :-1] * 8).astype(np.int8)
    ci, cj = np.nonzero((case > 0) & (case < 15))

    # Crossing point of every grid edge: horizontal (i, j)-(i, j+1), vertical (i, j)-(i+1, j).
    def hpoint(i, j):
        a, c = f[i, j], f[i, j + 1]
        return np.column_stack([j + (level - a) / (c - a), i.astype(float)])

    def vpoint(i, j):
        a, c = f[i, j], f[i + 1, j]
        return np.column_stack([j.astype(float), i + (level - a) / (c - a)])

    def edge_id(e, i, j):
        if e == "T":
            return i * W + j
        if e == "B":
            return (i + 1) * W + j
        if e == "L":
            return H * W + i * W + j
        return H * W + i * W + j + 1

    froms, tos, starts = [], [], []
    cc = case[ci, cj]
    for k in np.unique(cc):
        sel = cc == k
        i, j = ci[sel], cj[sel]
        for e1, e2 in _CASES[int(k)]:
            froms.append(edge_id(e1, i, j))
            tos.append(edge_id(e2, i, j))
            if e1 in "TB":
                starts.append(hpoint(i if e1 == "T" else i + 1, j))
            else:
                starts.append(vpoint(i, j if e1 == "L" else j + 1))
    if not froms:
        return np.zeros((0, 2))
    fr = np.concatenate(froms)
    to = np.concatenate(tos)
    pts = np.concatenate(starts)
    order = np.argsort(fr)
    fr_sorted = fr[order]
    pos = np.searchsorted(fr_sorted, to)
    pos = np.clip(pos, 0, len(fr) - 1)
    ok = fr_sorted[pos] == to
    nxt = np.where(ok, order[pos], -1)  # segment index that follows each segment
    nxt_list = nxt.tolist()
    # Follow the successor links; keep the longest loop.
    seen = np.zeros(len(fr), dtype=bool)
    best: list[int] = []
    for start in range(len(fr)):
        if seen[start]:
            continue
        loop = []
        cur = start
        while cur >= 0 and not seen[cur]:
            seen[cur] = True
            loop.append(cur)
            cur = nxt_list[cur]
        if len(loop) > len(best):
            best = loop
    return pts[best]


def polygon_area(pts: np.ndarray) -> float:
    """Signed shoelace area of a closed polyline (positive: counter-clockwise in x-right,
    y-up axes)."""
    x, y = pts[:, 0], pts[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def polyline_length(pts: np.ndarray) -> float:
    """Length of a closed polyline."""
    return float(np.linalg.norm(np.roll(pts, -1, axis=0) - pts, axis=1).sum())


@dataclass(frozen=True)
class Line:
    """A fitted straight edge: a point on it, its unit direction (along the contour) and
    the contour points used (count, length in px)."""

    point: np.ndarray
    direction: np.ndarray
    n_points: int
    length: float
    rms: float


def fit_line(pts: np.ndarray) -> Line:
    """Total-least-squares line through points ``(N, 2)`` (the principal direction of their
    scatter, in closed form for 2-D), directed from the first point towards the last."""
    c = pts.mean(axis=0)
    dx, dy = pts[:, 0] - c[0], pts[:, 1] - c[1]
    sxx, syy, sxy = float(dx @ dx), float(dy @ dy), float(dx @ dy)
    phi = 0.5 * math.atan2(2.0 * sxy, sxx - syy)
    d = np.array([math.cos(phi), math.sin(phi)])
    if (pts[-1, 0] - pts[0, 0]) * d[0] + (pts[-1, 1] - pts[0, 1]) * d[1] < 0:
        d = -d
    # Smallest eigenvalue of the scatter matrix: the residual sum of squares.
    tr, det = sxx + syy, sxx * syy - sxy * sxy
    lam_min = 0.5 * tr - math.sqrt(max(0.25 * tr * tr - det, 0.0))
    rms = math.sqrt(max(lam_min, 0.0) / len(pts))
    return Line(c, d, len(pts), float(math.hypot(*(pts[-1] - pts[0]))), rms)


def intersect(a: Line, b: Line) -> np.ndarray | None:
    """Intersection of two lines (None when nearly parallel)."""
    A = np.column_stack([a.direction, -b.direction])
    if abs(np.linalg.det(A)) < 1e-6:
        return None
    s = np.linalg.solve(A, b.point - a.point)
    return a.point + s[0] * a.direction


@dataclass(frozen=True)
class Polygon:
    """The contour as straight edges and corners.

    Attributes:
        lines: the fitted edges in contour order.
        corners: ``(n, 2)``: corner k is where line k-1 meets line k.
        convex: ``(n,)`` whether corner k is convex.
    """

    lines: tuple[Line, ...]
    corners: np.ndarray
    convex: np.ndarray


def turning_angles(contour: np.ndarray, span: float) -> np.ndarray:
    """The differential chain code at each contour point: the signed angle between the
    chords to the points ``span`` px of arc length behind and ahead (rad)."""
    n = len(contour)
    seg = np.linalg.norm(np.roll(contour, -1, axis=0) - contour, axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])  # s[i]: arc length at point i; s[n]: total
    total = s[-1]
    s3 = np.concatenate([s[:-1] - total, s[:-1], s[:-1] + total])
    p3 = np.vstack([contour, contour, contour])
    base = s[:-1]
    ib = np.searchsorted(s3, base - span)
    ia = np.searchsorted(s3, base + span)
    back = contour - p3[np.clip(ib, 0, 3 * n - 1)]
    ahead = p3[np.clip(ia, 0, 3 * n - 1)] - contour
    cross = back[:, 0] * ahead[:, 1] - back[:, 1] * ahead[:, 0]
    return np.arctan2(cross, np.einsum("ij,ij->i", back, ahead))


def _fit_edges(contour: np.ndarray, peaks: list[int]) -> list[Line]:
    n, m = len(contour), len(peaks)
    lines = []
    for k in range(m):
        a, b = peaks[k], peaks[(k + 1) % m]
        idx = (
            np.arange(a, b + 1) if b > a else np.concatenate([np.arange(a, n), np.arange(0, b + 1)])
        )
        pts = contour[idx]
        cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
        trim = min(FIT_TRIM_PX, 0.2 * cum[-1])
        keep = (cum >= trim) & (cum <= cum[-1] - trim)
        if keep.sum() < 3:
            keep[:] = True
        lines.append(fit_line(pts[keep]))
    return lines


def split_segments(contour: np.ndarray) -> Polygon | None:
    """Split a closed contour into straight edges at its corners; None when fewer than three
    edges remain (a round or ragged outline).

    Corners are the peaks of the differential chain code (:func:`turning_angles` over
    :data:`CORNER_SPAN_PX`) above :data:`CORNER_TURN`; edges are the runs between them,
    refitted by total least squares without :data:`FIT_TRIM_PX` at either end; the corners
    are the intersections of consecutive fitted edges.
    """
    n = len(contour)
    if n < 12:
        return None
    turn = turning_angles(contour, CORNER_SPAN_PX)
    strong = np.abs(turn) > CORNER_TURN
    if strong.all() or not strong.any():
        return None
    # Runs of strong turning (cyclic): the peak of each run is a corner.
    start = int(np.flatnonzero(~strong)[0])
    order = np.roll(np.arange(n), -start)
    st = strong[order]
    peaks = []
    k = 0
    while k < n:
        if st[k]:
            j = k
            while j < n and st[j]:
                j += 1
            run = order[k:j]
            peaks.append(int(run[np.argmax(np.abs(turn[run]))]))
            k = j
        else:
            k += 1
    # Corners closer than MIN_EDGE_PX along the contour: keep the sharper.
    seg = np.linalg.norm(np.roll(contour, -1, axis=0) - contour, axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    total = s[-1]
    peaks.sort()
    changed = True
    while changed and len(peaks) >= 3:
        changed = False
        for i in range(len(peaks)):
            a, b = peaks[i], peaks[(i + 1) % len(peaks)]
            gap = (s[b] - s[a]) % total
            if gap < MIN_EDGE_PX:
                drop = a if abs(turn[a]) < abs(turn[b]) else b
                peaks.remove(drop)
                changed = True
                break
    if len(peaks) < 3:
        return None
    # Fit the edges; merge nearly collinear neighbours and drop edges shorter than
    # MIN_EDGE_PX between their corners, until stable.
    while True:
        if len(peaks) < 3:
            return None
        lines = _fit_edges(contour, peaks)
        m = len(peaks)
        dirs = np.array([ln.direction for ln in lines])
        bend = np.abs(
            np.arctan2(
                np.roll(dirs, 1, axis=0)[:, 0] * dirs[:, 1]
                - np.roll(dirs, 1, axis=0)[:, 1] * dirs[:, 0],
                np.einsum("ij,ij->i", np.roll(dirs, 1, axis=0), dirs),
            )
        )
        k = int(np.argmin(bend))
        if bend[k] < MERGE_ANGLE:
            del peaks[k]
            continue
        corners = [intersect(lines[k - 1], lines[k]) for k in range(m)]
        if any(c is None for c in corners):
            return None
        L = [np.linalg.norm(corners[(k + 1) % m] - corners[k]) for k in range(m)]
        k = int(np.argmin(L))
        if L[k] < MIN_EDGE_PX:
            a_, b_ = k, (k + 1) % m
            del peaks[a_ if abs(turn[peaks[a_]]) < abs(turn[peaks[b_]]) else b_]
            continue
        break
    corners = np.array(corners)
    orient = np.sign(polygon_area(contour)) or 1.0
    return Polygon(tuple(lines), corners, np.sign(turn[peaks]) == orient)
