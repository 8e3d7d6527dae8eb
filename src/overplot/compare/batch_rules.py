"""The engine's decisions over a whole flight's arrays, by the live rules themselves: when
the aircraft is trimmed (``TrimWatcher``'s rule, on ``replay.at_trim``) and what the session
sees at each tick (``at_ticks``); where each maneuver starts and ends and the next initialize
comes is ``batch_decisions.decide_segment``'s compiled walk."""

from __future__ import annotations

from typing import Any

import numpy as np

from overplot.lti.statespace import FloatArray


def trimmed_frames(
    t: FloatArray, quiet: Any, quiet_s: float
) -> np.ndarray[Any, np.dtype[np.bool_]]:
    """``TrimWatcher.update`` of every frame: quiet since a run's first quiet frame."""
    q = np.broadcast_to(np.asarray(quiet, dtype=bool), t.shape)
    starts = q & ~np.concatenate(([False], q[:-1]))
    first = np.maximum.accumulate(np.where(starts, np.arange(t.size), 0))
    return q & (t - t[first] >= quiet_s)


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
