"""The engine's decisions over a whole flight's arrays, by the live rules themselves: when
the aircraft is trimmed (``TrimWatcher``'s rule, on ``replay.at_trim``) and what the session
sees at each tick (``at_ticks``, by ``ticks_rows``' compiled walk); where each maneuver
starts and ends and the next initialize comes is ``batch_decisions.decide_segment``'s
compiled walk."""

from __future__ import annotations

from typing import Any

import numpy as np

from overplot.aircraft.compiled import compiled
from overplot.compare.batch_decisions import tick_at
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
    and every channel at them as the session interpolates (ticks, channels; a view of
    ``ticks_rows``' rows, a channel's ticks contiguous). A segment's values are the same,
    bit for bit, whichever ticks are computed with it."""
    ticks, rows = ticks_rows(
        t, np.ascontiguousarray(frames, dtype=np.float64),
        np.asarray(firsts, dtype=np.int64), np.asarray(sizes, dtype=np.int64), dt,
    )  # fmt: skip
    if ticks.size and not np.isfinite(ticks[-1]):
        raise ValueError("a tick after the last frame")
    return ticks, rows.T


@compiled
def ticks_rows(
    t: FloatArray, frames: FloatArray, firsts: IntArray, sizes: IntArray, dt: float
) -> tuple[FloatArray, FloatArray]:
    """``segment_ticks``' ticks and values as rows (channels, ticks), in one walk: tick k
    of an initialize at ``t_init`` is ``np.round(t_init + k dt, 9)`` (``tick_at``),
    processed by the first frame after the initialize whose time reaches it (within 1e-9),
    the channels interpolated between that frame and the one before unless it is on the
    tick. A tick no frame reaches is NaN (``segment_ticks`` refuses it)."""
    n_frames, n_channels = frames.shape
    total = 0
    for i in range(sizes.size):
        total += sizes[i]
    ticks = np.empty(total)
    rows = np.empty((n_channels, total))
    g = 0
    for i in range(sizes.size):
        first = firsts[i]
        j = first + 1
        for k in range(sizes[i]):
            tick = tick_at(t[first], k, dt)
            while j < n_frames and t[j] + 1e-9 < tick:
                j += 1
            if j == n_frames:  # past the flight: the rest of the ticks unreached
                ticks[g:] = np.nan
                rows[:, g:] = np.nan
                return ticks, rows
            ticks[g] = tick
            if abs(t[j] - tick) < 1e-9:
                for c in range(n_channels):
                    rows[c, g] = frames[j, c]
            else:
                w = (tick - t[j - 1]) / (t[j] - t[j - 1])
                for c in range(n_channels):
                    before = frames[j - 1, c]
                    rows[c, g] = before + w * (frames[j, c] - before)
            g += 1
    return ticks, rows


@compiled
def minus_trims(
    rows: FloatArray, channels: IntArray, trims: FloatArray, starts: IntArray
) -> FloatArray:
    """``rows[channels]`` (channels, ticks) less each segment's trim (``trims``: a segment
    a row, a channel a column) over the segment's ticks (first ticks ``starts``)."""
    total = rows.shape[1]
    out = np.empty((channels.size, total))
    for s in range(starts.size):
        end = starts[s + 1] if s + 1 < starts.size else total
        for c in range(channels.size):
            trim = trims[s, c]
            for g in range(starts[s], end):
                out[c, g] = rows[channels[c], g] - trim
    return out
