"""The engine's decisions over a whole flight's arrays, by the live rules themselves: when
the aircraft is trimmed (``TrimWatcher``'s rule, on ``replay.at_trim``) and where each
maneuver starts and ends (``ManeuverTracker.update``'s, on ``maneuver.too_long`` and
``gone_quiet``), and what the session sees at each tick (``at_ticks``)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from overplot.compare.maneuver import END_OF_DATA, QUIET, TOO_LONG, gone_quiet, too_long
from overplot.lti.statespace import FloatArray


def trimmed_frames(
    t: FloatArray, quiet: Any, quiet_s: float
) -> np.ndarray[Any, np.dtype[np.bool_]]:
    """``TrimWatcher.update`` of every frame: quiet since a run's first quiet frame."""
    q = np.broadcast_to(np.asarray(quiet, dtype=bool), t.shape)
    starts = q & ~np.concatenate(([False], q[:-1]))
    first = np.maximum.accumulate(np.where(starts, np.arange(t.size), 0))
    return q & (t - t[first] >= quiet_s)


def maneuver_spans(
    ticks: FloatArray, moving: np.ndarray[Any, np.dtype[np.bool_]], quiet_s: float, max_s: float
) -> tuple[list[tuple[int, int]], list[str]]:
    """``ManeuverTracker.update`` over a segment's ticks, armed from the first: each
    maneuver's start and ending tick (``ticks.size`` and beyond: still open), and why."""
    size = ticks.size
    last_input = np.maximum.accumulate(np.where(moving, np.arange(size), -1))
    spans: list[tuple[int, int]] = []
    reasons: list[str] = []
    pos, held = 0, False
    while pos < size:
        if held:  # closed as too long with the input held: wait for the controls to centre
            free = np.flatnonzero(~moving[pos:])
            if not free.size:
                break
            pos += int(free[0]) + 1
            held = False
        starts = np.flatnonzero(moving[pos:])
        if not starts.size:
            break
        s = pos + int(starts[0])
        stop = min(size, s + 2 + math.ceil(max_s / (ticks[1] - ticks[0] if size > 1 else 1)))
        after = np.arange(s + 1, stop)
        long = too_long(ticks[after] - ticks[s], max_s)
        quiet = gone_quiet(ticks[after] - ticks[last_input[after]], quiet_s)
        hit = np.flatnonzero(long | quiet)
        if not hit.size:
            spans.append((s, size + 1))
            reasons.append(END_OF_DATA)
            break
        e = int(after[hit[0]])
        spans.append((s, e))
        reasons.append(TOO_LONG if long[hit[0]] else QUIET)
        held = bool(long[hit[0]] and moving[e])
        pos = e + 1
    return spans, reasons


def at_ticks(
    t: FloatArray, frames: FloatArray, t_init: float, dt: float, first: int, n: int
) -> tuple[FloatArray, FloatArray]:
    """Ticks 0..n-1 of an initialize at ``t_init`` (frame ``first``), processed by the
    frames (times ``t``, values ``frames``) after it, and every channel there as the session
    interpolates them (a prefix of the ticks has the prefix of the values, bit for bit)."""
    ticks = np.round(t_init + np.arange(n) * dt, 9)
    ticks = ticks[ticks <= t[-1] + 1e-9]
    # the frame processing each tick, searched among the frames from ``first`` to the first
    # one past the last tick (beyond it every frame qualifies), not over the whole flight
    hi = int(np.searchsorted(t, ticks[-1], side="right")) + 1 if ticks.size else first
    j = first + np.searchsorted(t[first : hi + 1] + 1e-9, ticks, side="left")
    j = np.maximum(j, first + 1)
    exact = np.abs(t[j] - ticks) < 1e-9
    at = frames[j]  # whole rows gathered: an index pair a sample (np.ix_) is slower
    if exact.all():  # ticks on the frames (a steady stream): nothing to interpolate
        return ticks, at
    w = ((ticks - t[j - 1]) / (t[j] - t[j - 1]))[:, None]
    before = frames[j - 1]
    return ticks, np.where(exact[:, None], at, before + w * (at - before))
