"""The batch path's detectors: the live session's own (``compare.detection.Detection``, reset
as an initialize resets it), fed only the ticks where their state can change, so that one
segment of a flight costs its conditions' ticks, not all of its ticks, with the live events;
the divergence detectors' events are found from the runs of their condition (``span_events``,
the ``SpanDetector`` rules over the runs' edges), not stepped at all.

Why that is exact: a span detector (position limit, divergence) does nothing on a tick where
its condition is false unless it is the first more than ``bridge_s`` after the last true one
(``FOLLOW`` ticks cover it); a rate burst changes only on a difference at the limit step and
on the tick after (a quiet tick between two fed ones is fed as a break: no difference). The
order of the events is the live list's: per tick, the demand events of the limits that
closed, the surfaces' events that opened, then the divergences that opened.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from overplot.compare.batch_kernels import restarted_peak
from overplot.compare.detection import demand_watch, surface_detectors
from overplot.compare.detectors import Event, SpanDetector, on_position_limit
from overplot.compare.noise import BAND_NOISE_SIGMA, widened
from overplot.compare.saturation import PositionNoise
from overplot.compare.session import ComparisonSession
from overplot.lti.statespace import FloatArray

FOLLOW = 4  # ticks fed after a true one: past a span detector's two-tick bridge


@dataclass(frozen=True)
class SegmentTicks:
    """One initialize's ticks and what the session had at each."""

    ticks: FloatArray
    measured: Mapping[str, FloatArray]  # absolute
    predicted: Mapping[str, Mapping[str, FloatArray]]
    trim: Mapping[str, float]


def _fed(true: np.ndarray[Any, np.dtype[np.bool_]], before: int, after: int) -> list[int]:
    """The ticks to feed: each true one with ``before`` ticks before it and ``after`` after."""
    at = np.flatnonzero(true)
    if not at.size:
        return []
    offsets = np.arange(-before, after + 1)
    near = np.unique((at[:, None] + offsets[None, :]).reshape(-1))
    return near[(near >= 0) & (near < true.size)].tolist()  # type: ignore[no-any-return]


def span_events(
    detector: SpanDetector,
    ticks: FloatArray,
    active: np.ndarray[Any, np.dtype[np.bool_]],
    resets: Sequence[int] = (),
) -> list[tuple[int, Event]]:
    """``detector`` (fresh) fed every tick's condition and finished: each event with the tick
    it opened on, found from the runs of the condition, not tick by tick. The live rules: a
    run starts where the condition holds again more than ``bridge_s`` after it last held; an
    event opens on a run's first tick ``hold_s`` (less 1e-9) after the run's start, unless one
    is open; an open event closes at its last true tick once a false tick comes more than
    ``bridge_s`` after it (a true one does not close it: the runs merge), or at the end.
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
    out: list[tuple[int, Event]] = []
    event: Event | None = None
    for r, (f, k, close) in enumerate(
        zip(first.tolist(), opens.tolist(), closes[first].tolist(), strict=True)
    ):
        if close and event is not None:
            event.t_end = float(t[last[r - 1]])
            event = None
        if event is None and k >= 0:
            event = Event(detector.kind, detector.channel, float(t[f]), detail=detector.detail)
            out.append((int(at[k]), event))
    if event is not None:
        event.t_end = float(t[-1])
    return out


def segment_events(
    session: ComparisonSession,
    seg: SegmentTicks,
    surface_noise: Mapping[str, PositionNoise],
    diverged: Sequence[tuple[int, int, Event]] = (),
) -> list[Event]:
    """The events of one segment, in the order the live session lists them: the surfaces'
    found here, the divergences' given (``flight_divergences``' of the segment: its tick,
    the detector's place, the event)."""
    limits, dt = session.detection.limits, session.dt_s
    # the surfaces' detectors as ``Detection.reset`` makes them (the rest it resets is unused)
    bursts, positions = surface_detectors(limits, surface_noise, dt)
    size = seg.ticks.size
    ticks = seg.ticks.tolist()
    found: list[tuple[int, int, int, Event]] = []  # tick, phase, detector, event

    def demands(event: Event, surface: str, kind: str, delivered: float, at: int, sub: int) -> None:
        """The demand events of a limit's event closed at tick ``at`` (``Detection._closed``)."""
        lo = event.t_start - dt - 1e-9
        hi = (event.t_end if event.t_end is not None else event.t_start) + dt + 1e-9
        near = (seg.ticks >= lo) & (seg.ticks <= hi) & (np.arange(size) <= at)
        span = np.flatnonzero(near).tolist()
        rate_name = surface.removesuffix("_deg") + "_rate_dps"
        for source, values in seg.predicted.items():
            if kind == "demanded_travel":
                if surface not in values:
                    continue
                asked = seg.trim.get(surface, 0.0) + values[surface]
            else:
                if surface not in bursts or rate_name not in values:
                    continue
                asked = values[rate_name]
            watch = demand_watch(kind, surface, source, limits[surface], dt)
            for i in span:
                watch.note(ticks[i], float(asked[i]), event.t_start)
            if (demand := watch.closed(event, delivered)) is not None:
                found.append((at, 0, sub, demand))

    sub = 0
    for surface, burst in bursts.items():
        x = seg.measured.get(surface)
        if x is not None:
            d = np.diff(x)
            step = np.isfinite(x[1:]) & np.isfinite(x[:-1]) & ~(np.abs(d) < burst.threshold)
            prev = -2
            for i in _fed(np.concatenate(([False], step)), 1, 1):
                if i > 0 and i != prev + 1:
                    burst.update(ticks[i - 1], math.nan)  # the quiet ticks between: a break
                event = burst.update(ticks[i], float(x[i]))
                if event is not None and event.t_end is None:
                    found.append((i, 1, sub, event))
                elif event is not None:
                    demands(event, surface, "demanded_rate", burst.delivered_dps, i, sub)
                prev = i
            if (event := burst.finish()) is not None:
                demands(event, surface, "demanded_rate", burst.delivered_dps, size, sub)
        sub += 1
    for surface, detector in positions.items():
        x = seg.measured.get(surface)
        if x is not None:
            stopped = np.asarray(on_position_limit(x, limits[surface]), dtype=bool)
            delivered = math.nan
            for i in _fed(stopped, 0, FOLLOW):
                if stopped[i]:
                    delivered = float(x[i])
                event = detector.update(ticks[i], bool(stopped[i]))
                if event is not None and event.t_end is None:
                    found.append((i, 1, sub, event))
                elif event is not None:
                    demands(event, surface, "demanded_travel", delivered, i, sub)
            if (event := detector.finish()) is not None:
                demands(event, surface, "demanded_travel", delivered, size, sub)
        sub += 1
    found += [(i, 2, s, event) for i, s, event in diverged]
    found.sort(key=lambda f: (f[0], f[1], f[2]))
    return [f[3] for f in found]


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
