"""The batch path's span detectors over a whole flight: the divergence detectors' (and the
position limits', ``batch_surfaces``) events found from the runs of their condition
(``span_runs``, the live ``SpanDetector`` rules over the runs' edges), not stepped at all.

Why that is exact: a span detector does nothing on a tick where its condition is false unless
it is the first more than ``bridge_s`` after the last true one, and on a true tick only
where a run starts or first holds for ``hold_s``: the runs' edges are every tick that counts.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from overplot.compare.batch_kernels import restarted_peak
from overplot.compare.detectors import Event, SpanDetector
from overplot.compare.noise import BAND_NOISE_SIGMA, widened
from overplot.compare.session import ComparisonSession
from overplot.lti.statespace import FloatArray


def span_events(
    detector: SpanDetector,
    ticks: FloatArray,
    active: np.ndarray[Any, np.dtype[np.bool_]],
    resets: Sequence[int] = (),
) -> list[tuple[int, Event]]:
    """``span_runs`` without the events' last true ticks."""
    return [(i, event) for i, _, event in span_runs(detector, ticks, active, resets)]


def span_runs(
    detector: SpanDetector,
    ticks: FloatArray,
    active: np.ndarray[Any, np.dtype[np.bool_]],
    resets: Sequence[int] = (),
) -> list[tuple[int, int, Event]]:
    """``detector`` (fresh) fed every tick's condition and finished: each event with the tick
    it opened on and its last true tick, found from the runs of the condition, not tick by
    tick. The live rules: a run starts where the condition holds again more than ``bridge_s``
    after it last held; an event opens on a run's first tick ``hold_s`` (less 1e-9) after the
    run's start, unless one is open; an open event closes at its last true tick once a false
    tick comes more than ``bridge_s`` after it (a true one does not close it: the runs merge),
    or at the end.
    ``resets``: the ticks where the detector is reset (``finish`` then fresh: an initialize),
    so that one call covers every segment of a flight."""
    at = np.flatnonzero(active)
    if not at.size:
        return []
    t = ticks[at]
    gap = np.diff(t)
    split = np.concatenate(([True], gap > detector.bridge_s))
    # a false tick beyond the bridge before the next true one: the one just before it
    closes = np.concatenate(
        ([True], (np.diff(at) > 1) & (ticks[at[1:] - 1] - t[:-1] > detector.bridge_s))
    )
    if len(resets):  # a reset between two true ticks: a new run, the open event closed
        segment = np.searchsorted(np.asarray(resets), at, side="right")
        new = np.concatenate(([False], segment[1:] != segment[:-1]))
        split |= new
        closes |= new
    first = np.flatnonzero(split)
    run = np.cumsum(split) - 1
    held = t - t[first[run]] >= detector.hold_s - 1e-9
    # the first held tick of each run (-1: the run never held for hold_s)
    opens = np.full(first.size, -1)
    hit = np.flatnonzero(held)
    lead = hit[np.concatenate(([True], run[hit[1:]] != run[hit[:-1]]))] if hit.size else hit
    opens[run[lead]] = lead
    last = np.concatenate((first[1:] - 1, [at.size - 1]))
    out: list[tuple[int, int, Event]] = []
    event: Event | None = None
    for r, (f, k, close) in enumerate(
        zip(first.tolist(), opens.tolist(), closes[first].tolist(), strict=True)
    ):
        if close and event is not None:
            event.t_end = float(t[last[r - 1]])
            out[-1] = (out[-1][0], int(at[last[r - 1]]), event)
            event = None
        if event is None and k >= 0:
            event = Event(detector.kind, detector.channel, float(t[f]), detail=detector.detail)
            out.append((int(at[k]), -1, event))
    if event is not None:
        event.t_end = float(t[-1])
        out[-1] = (out[-1][0], int(at[-1]), event)
    return out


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
    size = ticks.size
    found: list[tuple[int, int, Event]] = []
    lengths = np.diff(np.append(np.asarray(starts, dtype=np.int64), size))
    bounds = np.asarray(sorted({*starts, *restarts}), dtype=np.int64)
    sub = 0
    for channel, band in det._bands.items():
        if channel not in delta:
            continue
        m = delta[channel]
        magnitude = np.where(np.isfinite(m), np.abs(m), 0.0)
        peak = restarted_peak(magnitude, bounds)
        tol = band.tolerance
        base = np.maximum(tol.abs, tol.rel * peak)
        noise = np.repeat([c.get(channel, math.nan) for c in channel_noise], lengths)
        with np.errstate(invalid="ignore"):
            width = np.where(np.isfinite(noise), np.hypot(base, BAND_NOISE_SIGMA * noise), base)
        for source, values in predicted.items():
            if channel not in values:
                sub += 1
                continue
            with np.errstate(invalid="ignore"):
                error = np.abs(m - values[channel])
                outside = error > width
                # where the test is within rounding of the band, the live scalar rule decides
                close = np.flatnonzero(np.abs(error - width) <= 1e-12 * np.abs(width))
            for i in close.tolist():
                outside[i] = float(error[i]) > widened(float(base[i]), float(noise[i]))
            detector = det._divergence[(source, channel)]
            for i, event in span_events(detector, ticks, outside, starts):
                found.append((i, sub, event))
            sub += 1
    return found
