"""The engine's decisions over a whole flight's arrays, by the live rules themselves: when
the aircraft is trimmed (``TrimWatcher``'s rule, on ``replay.at_trim``) and what the session
sees at each tick (``at_ticks``); where each maneuver starts and ends and the next initialize
comes is ``batch_decisions.decide_segment``'s compiled walk."""

from __future__ import annotations

from typing import Any

import numpy as np

from overplot.lti.statespace import FloatArray

IntArray = np.ndarray[Any, np.dtype[np.int64]]


def trimmed_frames(
    t: FloatArray, quiet: Any, quiet_s: float
) -> np.ndarray[Any, np.dtype[np.bool_]]:
    """``TrimWatcher.update`` of every frame: quiet since a run's first quiet frame."""
    q = np.broadcast_to(np.asarray(quiet, dtype=bool), t.shape)
    starts = q & ~np.concatenate(([False], q[:-1]))
    first = np.maximum.accumulate(np.where(starts, np.arange(t.size), 0))
    return q & (t - t[first] >= quiet_s)


def at_ticks(
    t: FloatArray, frames: FloatArray, first: int, dt: float, n: int
) -> tuple[FloatArray, FloatArray]:
    """Ticks 0..n-1 of an initialize at frame ``first`` (those up to the last frame),
    processed by the frames (times ``t``, values ``frames``) after it, and every channel
    there as the session interpolates them (``segment_ticks`` of one segment)."""
    ticks = np.round(t[first] + np.arange(n) * dt, 9)
    kept = int(np.count_nonzero(ticks <= t[-1] + 1e-9))
    return segment_ticks(t, frames, np.array([first]), np.array([kept]), dt)


def segment_ticks(
    t: FloatArray, frames: FloatArray, firsts: IntArray, sizes: IntArray, dt: float
) -> tuple[FloatArray, FloatArray]:
    """The ticks of every initialize (frames ``firsts``, ``sizes`` ticks each) end to end,
    and every channel at them as the session interpolates: tick k of an initialize at
    ``t_init`` is ``np.round(t_init + k dt, 9)``, processed by the first frame after the
    initialize whose time reaches it (within 1e-9), the channels interpolated between that
    frame and the one before unless it is on the tick. A segment's values are the same,
    bit for bit, whichever ticks are computed with it."""
    starts = np.cumsum(sizes) - sizes
    first = np.repeat(firsts, sizes)
    k = np.arange(first.size) - np.repeat(starts, sizes)
    ticks: FloatArray = np.round(t[first] + k.astype(np.float64) * dt, 9)
    j = np.maximum(np.searchsorted(t + 1e-9, ticks, side="left"), first + 1)
    exact = np.abs(t[j] - ticks) < 1e-9
    at = frames[j]  # whole rows gathered: an index pair a sample (np.ix_) is slower
    off = np.flatnonzero(~exact)  # interpolated: only the ticks between frames
    if off.size:
        w = ((ticks[off] - t[j[off] - 1]) / (t[j[off]] - t[j[off] - 1]))[:, None]
        before = frames[j[off] - 1]
        at[off] = before + w * (at[off] - before)
    return ticks, at
