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

from overplot.compare.detection import demand_watch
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
    delta: Mapping[str, FloatArray]  # minus trim
    predicted: Mapping[str, Mapping[str, FloatArray]]
    trim: Mapping[str, float]
    spans: Sequence[tuple[int, int]]  # each maneuver's first tick and ending tick


def _fed(true: np.ndarray[Any, np.dtype[np.bool_]], before: int, after: int) -> list[int]:
    """The ticks to feed: each true one with ``before`` ticks before it and ``after`` after."""
    at = np.flatnonzero(true)
    if not at.size:
        return []
    offsets = np.arange(-before, after + 1)
    near = np.unique((at[:, None] + offsets[None, :]).reshape(-1))
    return near[(near >= 0) & (near < true.size)].tolist()  # type: ignore[no-any-return]


def span_events(
    detector: SpanDetector, ticks: FloatArray, active: np.ndarray[Any, np.dtype[np.bool_]]
) -> list[tuple[int, Event]]:
    """``detector`` (fresh) fed every tick's condition and finished: each event with the tick
    it opened on, found from the runs of the condition, not tick by tick. The live rules: a
    run starts where the condition holds again more than ``bridge_s`` after it last held; an
    event opens on a run's first tick ``hold_s`` (less 1e-9) after the run's start, unless one
    is open; an open event closes at its last true tick once a false tick comes more than
    ``bridge_s`` after it (a true one does not close it: the runs merge), or at the end."""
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
    channel_noise: Mapping[str, float],
    surface_noise: Mapping[str, PositionNoise],
) -> list[Event]:
    """The events of one segment, in the order the live session lists them."""
    det = session.detection
    det.reset(seg.trim, surface_noise, channel_noise)
    dt = session.dt_s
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
                if surface not in det._rate_detectors or rate_name not in values:
                    continue
                asked = values[rate_name]
            watch = demand_watch(kind, surface, source, det.limits[surface], dt)
            for i in span:
                watch.note(ticks[i], float(asked[i]), event.t_start)
            if (demand := watch.closed(event, delivered)) is not None:
                found.append((at, 0, sub, demand))

    sub = 0
    for surface, burst in det._rate_detectors.items():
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
    for surface, detector in det._position_detectors.items():
        x = seg.measured.get(surface)
        if x is not None:
            stopped = np.asarray(on_position_limit(x, det.limits[surface]), dtype=bool)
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
    _divergences(det._bands, det._divergence, seg, found)
    found.sort(key=lambda f: (f[0], f[1], f[2]))
    return [f[3] for f in found]


def _divergences(
    bands: Mapping[str, Any],
    detectors: Mapping[tuple[str, str], SpanDetector],
    seg: SegmentTicks,
    found: list[tuple[int, int, int, Event]],
) -> None:
    """Each prediction against its channel's band (``Detection.diverge``), the band's peak
    restarting with each maneuver (``restart_bands``)."""
    size = seg.ticks.size
    restarts = sorted({0, *(s for s, _ in seg.spans if s < size)})
    sub = 0
    for channel, band in bands.items():
        if channel not in seg.delta:
            continue
        m = seg.delta[channel]
        magnitude = np.where(np.isfinite(m), np.abs(m), 0.0)
        peak = np.empty(size)
        for a, b in zip(restarts, [*restarts[1:], size], strict=True):
            peak[a:b] = np.maximum.accumulate(magnitude[a:b]) if b > a else peak[a:b]
        tol = band.tolerance
        base = np.maximum(tol.abs, tol.rel * peak)
        width = (
            base if not math.isfinite(band.noise) else np.hypot(base, BAND_NOISE_SIGMA * band.noise)
        )
        for source, values in seg.predicted.items():
            if channel not in values:
                sub += 1
                continue
            with np.errstate(invalid="ignore"):
                error = np.abs(m - values[channel])
                outside = error > width
                # where the test is within rounding of the band, the live scalar rule decides
                close = np.flatnonzero(np.abs(error - width) <= 1e-12 * np.abs(width))
            for i in close.tolist():
                outside[i] = float(error[i]) > widened(float(base[i]), band.noise)
            for i, event in span_events(detectors[(source, channel)], seg.ticks, outside):
                found.append((i, 2, sub, event))
            sub += 1
