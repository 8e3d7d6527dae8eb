"""One initialize's decisions in one compiled walk: the ticks the session makes after it,
the maneuvers ``ManeuverTracker.update`` starts and ends on them and the frame of the next
initialize, stepped tick by tick and frame by frame as the engine does, instead of numpy
temporaries over a look-ahead doubled until the segment's end.

The arithmetic is ``batch_rules.at_ticks``' to the bit: each tick ``np.round(t_init + k dt,
9)`` (numpy's rule: times 1e9, to the even integer, over 1e9), the frame processing it the
first whose time plus 1e-9 reaches it, the channel interpolated between that frame and the
one before unless the frame is on the tick. The rules are the live ones': a channel moves
when beyond its threshold (``maneuver.any_moving``), a maneuver ends when ``too_long``
(``max_s - 1e-9``) or quiet for ``quiet_s`` (``gone_quiet``), one closed too long with the
input held is not followed until the controls centre; the next initialize is the first
trimmed frame after a maneuver has ended with none open.
"""

from __future__ import annotations

import numpy as np

from overplot.aircraft.compiled import compiled
from overplot.compare.maneuver import END_OF_DATA, QUIET, TOO_LONG
from overplot.lti.statespace import FloatArray

IntArray = np.ndarray  # int64 arrays (numba takes no generic aliases)
REASONS = (QUIET, TOO_LONG, END_OF_DATA)  # the walk's ending codes 0, 1, 2
TICK_DECIMALS = 9  # the session's ticks, rounded to the nanosecond (``at_ticks``)
SPANS_AT_ONCE = 16  # the maneuvers a walk makes room for (more: walked again)


@compiled
def tick_at(t_init: float, k: int, dt: float) -> float:
    """``np.round(t_init + k * dt, 9)`` of tick ``k`` (numpy's rounding, to the bit)."""
    scale = 10.0**TICK_DECIMALS
    return float(np.rint((t_init + float(k) * dt) * scale) / scale)


def decide_segment(
    t: FloatArray,
    values: FloatArray,
    watched: IntArray,
    trim: FloatArray,
    thresholds: FloatArray,
    trimmed: np.ndarray,
    first: int,
    dt: float,
    quiet_s: float,
    max_s: float,
) -> tuple[int, int, IntArray]:
    """The initialize at frame ``first``: the number of its ticks, the frame of the next
    initialize (-1: none) and its maneuvers as rows (start tick, ending tick, reason code
    of ``REASONS``; an open one's ending tick is the segment's tick count). ``watched``: the
    columns of ``values`` that start a maneuver, with their ``trim`` and ``thresholds``."""
    rows = SPANS_AT_ONCE
    while True:  # a walk with more maneuvers than rows is walked again with room for them
        spans = np.empty((rows, 3), dtype=np.int64)
        size, next_init, count = decide_walk(
            t, values, watched, trim, thresholds, trimmed, first, dt, quiet_s, max_s, spans
        )
        if count <= rows:
            return size, next_init, spans[:count]
        rows = count


@compiled
def decide_walk(
    t: FloatArray,
    values: FloatArray,
    watched: IntArray,
    trim: FloatArray,
    thresholds: FloatArray,
    trimmed: np.ndarray,
    first: int,
    dt: float,
    quiet_s: float,
    max_s: float,
    spans: IntArray,
) -> tuple[int, int, int]:
    """``decide_segment``'s walk, its maneuvers written to ``spans`` while they fit and
    counted (the count returned); a buffer grown in the loop would be reference-counted
    at every tick, twice the walk's time."""
    n_frames = t.size
    t_init = t[first]
    last_t = t[n_frames - 1] + 1e-9
    room = spans.shape[0]
    count = 0
    active, held, ended = False, False, False
    start_t, last_input_t = 0.0, 0.0
    k = 0  # the next tick
    j = first + 1  # the frame processing tick k
    tick = tick_at(t_init, 0, dt)
    for f in range(first + 1, n_frames):
        reach = t[f] + 1e-9
        while tick <= reach and tick <= last_t:
            while t[j] + 1e-9 < tick:
                j += 1
            moving = False
            exact = abs(t[j] - tick) < 1e-9
            w = 0.0 if exact else (tick - t[j - 1]) / (t[j] - t[j - 1])  # on a frame: none
            for c in range(watched.size):
                at = values[j, watched[c]]
                if not exact:
                    before = values[j - 1, watched[c]]
                    at = before + w * (at - before)
                if abs(at - trim[c]) > thresholds[c]:
                    moving = True
            if moving:
                last_input_t = tick
            else:
                held = False
            if not active and moving and not held:
                if count < room:
                    spans[count, 0] = k
                count += 1
                active, start_t = True, tick
            elif active:
                if tick - start_t >= max_s - 1e-9:
                    if count <= room:
                        spans[count - 1, 1], spans[count - 1, 2] = k, 1
                    held, active, ended = moving, False, True
                elif tick - last_input_t >= quiet_s:
                    if count <= room:
                        spans[count - 1, 1], spans[count - 1, 2] = k, 0
                    active, ended = False, True
            k += 1
            tick = tick_at(t_init, k, dt)
        if trimmed[f] and ended and not active:
            return k, f, count
    if active and count <= room:
        spans[count - 1, 1], spans[count - 1, 2] = k, 2
    return k, -1, count
