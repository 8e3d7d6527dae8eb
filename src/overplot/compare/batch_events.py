"""The batch path's span detectors over a whole flight: the divergence detectors' (and the
position limits', ``batch_surfaces``) events, the live ``SpanDetector`` rules stepped over
every tick of every segment in one compiled walk (``span_walk``), the divergences' bands
over the flight in one compiled pass (``band_outside``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from overplot.aircraft.compiled import compiled
from overplot.compare.detectors import Event, SpanDetector
from overplot.compare.noise import BAND_NOISE_SIGMA, widened
from overplot.compare.session import ComparisonSession
from overplot.lti.statespace import FloatArray

IntArray = np.ndarray  # int64 index arrays (numba takes no generic aliases)
BoolArray = np.ndarray


def span_events(
    detector: SpanDetector,
    ticks: FloatArray,
    active: np.ndarray[Any, np.dtype[np.bool_]],
    resets: Sequence[int] = (),
) -> list[tuple[int, Event]]:
    """``span_runs`` without the events' last true and closing ticks."""
    return [(i, event) for i, _, _, event in span_runs(detector, ticks, active, resets)]


def span_runs(
    detector: SpanDetector,
    ticks: FloatArray,
    active: np.ndarray[Any, np.dtype[np.bool_]],
    resets: Sequence[int] = (),
) -> list[tuple[int, int, int, Event]]:
    """``detector`` (fresh) fed every tick's condition and finished: each event with the tick
    it opened on, its last true tick and the tick it closed on (-1: at a reset or the end, by
    ``finish``). ``resets``: the ticks where the detector is reset (``finish`` then fresh: an
    initialize), so that one call covers every segment of a flight."""
    reset = np.zeros(ticks.size, dtype=np.bool_)
    at = np.asarray(resets, dtype=np.int64)
    reset[at[at < ticks.size]] = True  # an empty segment at the end resets nothing
    opened, first, last, closed = span_walk(
        ticks, np.asarray(active, dtype=np.bool_), reset, detector.hold_s, detector.bridge_s
    )
    kind, channel, detail = detector.kind, detector.channel, detector.detail
    return [
        (i, g, c, Event(kind, channel, t0, t1, detail))
        for i, g, c, t0, t1 in zip(
            opened.tolist(), last.tolist(), closed.tolist(),
            ticks[first].tolist(), ticks[last].tolist(), strict=True,
        )
    ]  # fmt: skip


@compiled
def span_walk(
    ticks: FloatArray, active: BoolArray, reset: BoolArray, hold_s: float, bridge_s: float
) -> tuple[IntArray, IntArray, IntArray, IntArray]:
    """``SpanDetector.update`` of each tick's condition, reset (``finish``, fresh) where
    ``reset``, finished at the end: each event's opening tick, first and last true ticks and
    closing tick (-1: by ``finish``)."""
    size = ticks.size
    opened = np.empty(size, dtype=np.int64)
    first = np.empty(size, dtype=np.int64)
    last = np.empty(size, dtype=np.int64)
    closed = np.empty(size, dtype=np.int64)
    count, start, end = 0, -1, -1  # the run's first true tick, the last one (-1: none)
    is_open = False
    for i in range(size):
        if reset[i]:
            if is_open:
                last[count - 1] = end
            is_open, start, end = False, -1, -1
        t = ticks[i]
        if active[i]:
            if start < 0 or (end >= 0 and t - ticks[end] > bridge_s):
                start = i
            end = i
            if not is_open and t - ticks[start] >= hold_s - 1e-9:
                opened[count], first[count], closed[count] = i, start, -1
                count += 1
                is_open = True
        elif end >= 0 and t - ticks[end] > bridge_s:
            start = -1
            if is_open:
                last[count - 1], closed[count - 1] = end, i
                is_open = False
    if is_open:
        last[count - 1] = end
    return opened[:count].copy(), first[:count].copy(), last[:count].copy(), closed[:count].copy()


def flight_divergences(
    session: ComparisonSession,
    ticks: FloatArray,
    delta: Mapping[str, FloatArray],
    predicted: Mapping[str, Mapping[str, FloatArray]],
    starts: Sequence[int],
    restarts: Sequence[int],
    channel_noise: Sequence[Mapping[str, float]],
) -> list[tuple[int, int, Event]]:
    """Each prediction against its channel's band (``Detection.diverge``) over every segment
    of a flight at once: the tick, the detector's place in the live order and the event. The
    segments (first ticks ``starts``, each with its trim window's ``channel_noise``) reset the
    detectors; the band's peak restarts with each segment and maneuver (``restarts``)."""
    det = session.detection
    det.reset({})  # the bands' tolerances and fresh detectors (their rules, not their noise)
    found: list[tuple[int, int, Event]] = []
    first = np.asarray(starts, dtype=np.int64)
    bounds = np.asarray(sorted({*starts, *restarts}), dtype=np.int64)
    sub = 0
    for channel, band in det._bands.items():
        if channel not in delta:
            continue
        m = delta[channel]
        tol = band.tolerance
        noise = np.array([c.get(channel, math.nan) for c in channel_noise], dtype=np.float64)
        for source, values in predicted.items():
            if channel not in values:
                sub += 1
                continue
            outside, close, base, at = band_outside(
                m, values[channel], bounds, first, tol.abs, tol.rel, noise, BAND_NOISE_SIGMA
            )
            # where the test is within rounding of the band, the live scalar rule decides
            for i, b, k in zip(close.tolist(), base.tolist(), at.tolist(), strict=True):
                error = abs(float(m[i]) - float(values[channel][i]))
                outside[i] = error > widened(b, float(noise[k]))
            detector = det._divergence[(source, channel)]
            for i, event in span_events(detector, ticks, outside, starts):
                found.append((i, sub, event))
            sub += 1
    return found


@compiled
def band_outside(
    measured: FloatArray,
    predicted: FloatArray,
    restarts: IntArray,
    starts: IntArray,
    abs_tol: float,
    rel_tol: float,
    noise: FloatArray,
    sigmas: float,
) -> tuple[BoolArray, IntArray, FloatArray, IntArray]:
    """Each tick's residual outside its band (``ToleranceBand.width``: the tolerance, the
    largest ``|measured|`` since the last of ``restarts``, widened by ``sigmas`` of the
    segment's ``noise``, the segments' first ticks ``starts``), in one pass; and the ticks
    where the test is within 1e-12 of the band (their unwidened band, their segment), for
    the live scalar rule to decide (``math.hypot`` is not the C library's hypot)."""
    size = measured.size
    outside = np.zeros(size, dtype=np.bool_)
    close = np.empty(size, dtype=np.int64)
    close_base = np.empty(size)
    close_segment = np.empty(size, dtype=np.int64)
    peak, r, k, count = 0.0, 0, -1, 0
    base = width = s = 0.0
    noisy = False
    for i in range(size):
        changed = False
        while r < restarts.size and restarts[r] <= i:
            if restarts[r] == i:
                peak, changed = 0.0, True
            r += 1
        while k + 1 < starts.size and starts[k + 1] <= i:
            k += 1
            s = sigmas * noise[k]
            noisy, changed = math.isfinite(s), True
        v = measured[i]
        if abs(v) > peak:  # false for NaN
            peak, changed = abs(v), True
        if changed:  # the band moves only with its peak and its segment's noise
            base = max(abs_tol, rel_tol * peak)
            width = math.hypot(base, s) if noisy else base  # ``noise.widened``
        error = abs(v - predicted[i])
        outside[i] = error > width
        if abs(error - width) <= 1e-12 * width:
            close[count], close_base[count], close_segment[count] = i, base, k
            count += 1
    return outside, close[:count].copy(), close_base[:count].copy(), close_segment[:count].copy()
