"""Segmenting a demonstration into reach, grasp, transport and release (from flexion and motion).

- **Closure**: the mean flexion of all channels, per sample (dropped flexion interpolated).
  A glove's levels differ between people and calibrations, so the threshold is the demo's own:
  the two means of the closure values (1-D 2-means from the 5th and 95th percentiles); the hand
  closes when the closure rises above ``lo + 0.55 (hi - lo)`` and opens when it falls below
  ``lo + 0.45 (hi - lo)`` (hysteresis); closures shorter than :data:`MIN_HOLD_S` are ignored.
- **Motion**: the wrist's speed, from positions interpolated over the tracker's gaps, as the
  central difference over :data:`SPEED_WINDOW_S` (which averages the 8-12 Hz tremor and the
  tracker noise out); the
  hand is still below :data:`STILL_SPEED`.
- **A hold** is one closure: its *grasp window* is the still stretch around the moment the
  fingers closed (the wrist stays still while they close, then lifts), its *release window*
  the still stretch around the moment they open, each less :data:`MOTION_END_S` at its ends;
  the learner averages the wrist over each. Reach runs from the previous release (or the start)
  to the grasp, transport from the lift to the release window.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from iras.learning.demo_format import Demonstration
from iras.learning.errors import LearnError

#: The hand is still while its speed is below this (m/s).
STILL_SPEED = 0.02
#: Central-difference span of the speed (s).
SPEED_WINDOW_S = 0.2
#: Left out at each end of a still stretch (s): the slow end of a motion stays below
#: STILL_SPEED for a while, and its samples would pull the average towards the path.
MOTION_END_S = 0.2
#: A closure shorter than this is a twitch, not a grasp (s).
MIN_HOLD_S = 0.3
#: Samples this close to a flexion crossing are left out of the windows (s).
EDGE_S = 0.08
#: The closure must span at least this (degrees, mean over channels) to show any grasp.
MIN_CLOSURE_SPAN_DEG = 10.0
#: A window needs at least this many tracker readings.
MIN_WINDOW_SAMPLES = 5


@dataclass(frozen=True)
class Segment:
    """One phase: ``kind`` (reach, grasp, transport, release), from ``t0`` to ``t1`` (s)."""

    kind: str
    t0: float
    t1: float

    def to_json(self) -> dict:
        return {"kind": self.kind, "t0": round(self.t0, 3), "t1": round(self.t1, 3)}


@dataclass(frozen=True)
class Hold:
    """One closure of the hand (sample indices into the demonstration).

    Attributes:
        i_close, i_open: the samples where the fingers closed and opened.
        grasp: indices of the grasp window (still, fingers closed, before the lift).
        release: indices of the release window (still, fingers closed, before opening).
        transport: indices from the end of the grasp window to the start of the release window.
    """

    i_close: int
    i_open: int
    grasp: np.ndarray
    release: np.ndarray
    transport: np.ndarray


@dataclass(frozen=True)
class Segmentation:
    closure: np.ndarray
    speed: np.ndarray
    positions: np.ndarray
    holds: tuple[Hold, ...]
    segments: tuple[Segment, ...]
    threshold_deg: tuple[float, float]


def _fill(t: np.ndarray, x: np.ndarray) -> np.ndarray:
    ok = np.isfinite(x)
    if ok.sum() < 2:
        return np.where(ok, x, 0.0)
    return np.interp(t, t[ok], x[ok])


def closure_of(demo: Demonstration) -> np.ndarray:
    """Mean flexion per sample (degrees), gaps interpolated."""
    with np.errstate(all="ignore"):
        m = np.nanmean(demo.flex, axis=1) if demo.flex.shape[1] else np.zeros(len(demo.t))
    return _fill(demo.t, m)


def positions_of(demo: Demonstration) -> np.ndarray:
    """Wrist positions (N, 3), the tracker's gaps interpolated in time."""
    return np.column_stack([_fill(demo.t, demo.wrist[:, k]) for k in range(3)])


def speed_of(t: np.ndarray, pos: np.ndarray) -> np.ndarray:
    """Speed (m/s) as the central difference over SPEED_WINDOW_S."""
    half = SPEED_WINDOW_S / 2
    lo = np.searchsorted(t, t - half)
    hi = np.clip(np.searchsorted(t, t + half, side="right") - 1, 0, len(t) - 1)
    dt = np.maximum(t[hi] - t[lo], 1e-9)
    return np.linalg.norm(pos[hi] - pos[lo], axis=1) / dt


def _still_stretch(v: np.ndarray, i: int, lo_limit: int, hi_limit: int) -> tuple[int, int]:
    """The first and last index of the stretch of still samples (speed below STILL_SPEED)
    around sample ``i``, within ``lo_limit .. hi_limit``."""
    lo = hi = i
    while lo > lo_limit and v[lo - 1] < STILL_SPEED:
        lo -= 1
    while hi < hi_limit and v[hi + 1] < STILL_SPEED:
        hi += 1
    return lo, hi


def _two_means(x: np.ndarray) -> tuple[float, float]:
    lo, hi = np.percentile(x, 5), np.percentile(x, 95)
    for _ in range(50):
        thr = (lo + hi) / 2
        a, b = x[x < thr], x[x >= thr]
        if not len(a) or not len(b):
            break
        nlo, nhi = float(a.mean()), float(b.mean())
        if abs(nlo - lo) < 1e-6 and abs(nhi - hi) < 1e-6:
            break
        lo, hi = nlo, nhi
    return float(lo), float(hi)


def segment(demo: Demonstration) -> Segmentation:
    """Segment ``demo`` (see the module docstring).

    Raises:
        LearnError: the hand never closes, or a closure has no steady tracker reading.
    """
    t = demo.t
    c = closure_of(demo)
    pos = positions_of(demo)
    v = speed_of(t, pos)
    lo, hi = _two_means(c)
    if hi - lo < MIN_CLOSURE_SPAN_DEG:
        raise LearnError(
            float(t[0]),
            f"the hand never grasps: the mean flexion spans only {hi - lo:.1f} deg "
            f"(a grasp needs {MIN_CLOSURE_SPAN_DEG:.0f})",
        )
    on, off = lo + 0.55 * (hi - lo), lo + 0.45 * (hi - lo)
    closed = False
    spans: list[tuple[int, int]] = []
    start = 0
    for i, x in enumerate(c):
        if not closed and x > on:
            closed, start = True, i
        elif closed and x < off:
            closed = False
            spans.append((start, i))
    if closed:
        raise LearnError(
            float(t[start]), "the hand closes and never opens again: nothing is released"
        )
    spans = [(a, b) for a, b in spans if t[b] - t[a] >= MIN_HOLD_S]
    if not spans:
        raise LearnError(float(t[0]), "the hand never holds anything (no closure lasts 0.3 s)")
    valid = np.all(np.isfinite(demo.wrist), axis=1)
    holds: list[Hold] = []
    segs: list[Segment] = []
    prev_end = float(t[0])
    for a, b in spans:
        # the still stretch around the closing (the wrist does not move while the fingers
        # close), and the one around the opening, less half a speed window at each end
        g0, g1 = _still_stretch(v, a, lo_limit=0, hi_limit=b)
        r0, r1 = _still_stretch(v, b, lo_limit=g1, hi_limit=len(t) - 1)
        g0 = int(np.searchsorted(t, t[g0] + MOTION_END_S))
        g1 = int(np.searchsorted(t, t[g1] - MOTION_END_S))
        r0 = int(np.searchsorted(t, t[r0] + MOTION_END_S))
        r1 = int(np.searchsorted(t, t[r1] - MOTION_END_S))
        grasp = np.arange(g0, max(g0, g1))
        release = np.arange(min(r0, r1), r1)
        grasp, release = grasp[valid[grasp]], release[valid[release]]
        for name, w, at in (("grasp", grasp, a), ("release", release, b)):
            if len(w) < MIN_WINDOW_SAMPLES:
                raise LearnError(
                    float(t[at]),
                    f"the hand is never still at the {name} ({len(w)} steady tracker readings, "
                    f"need {MIN_WINDOW_SAMPLES}): its pose there is unknown",
                )
        still0 = a
        while still0 > 0 and v[still0 - 1] < STILL_SPEED:
            still0 -= 1
        segs.append(Segment("reach", prev_end, float(t[still0])))
        segs.append(Segment("grasp", float(t[still0]), float(t[grasp[-1]])))
        segs.append(Segment("transport", float(t[grasp[-1]]), float(t[release[0]])))
        after = b
        while after < len(t) - 1 and v[after] < STILL_SPEED:
            after += 1
        segs.append(Segment("release", float(t[release[0]]), float(t[after])))
        prev_end = float(t[after])
        holds.append(Hold(a, b, grasp, release, np.arange(grasp[-1], release[0] + 1)))
    return Segmentation(c, v, pos, tuple(holds), tuple(segs), (float(on), float(off)))


__all__ = ["STILL_SPEED", "Hold", "Segment", "Segmentation", "segment"]
