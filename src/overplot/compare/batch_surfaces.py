"""The batch path's surface detectors over a whole flight at once: the live rate saturation
(``saturation.BurstDetector``) and position limit (``detectors.position_limit``) rules, with
the demand events of the limits' events (``DemandWatch``), found from arrays of every segment
together instead of detectors set up and fed per segment.

A rate saturation is a run of two or more first differences of the position, in one
direction, each at least the segment's threshold (``detection.burst_threshold`` of its trim
window's ``PositionNoise``): the detector, reset at each initialize, sees no difference
across a segment's first tick, nor where a sample is NaN. It opens on the run's second
difference and closes on the tick after its last (a difference off the limit, the other
way, a NaN) or at the segment's end. A position limit is a span detector's over the ticks on
the travel (``batch_events.span_runs``, reset at each segment).

Each event is keyed as the live session lists it: its segment, the tick (in the segment; its
size for the end), the phase (0 the demand events of a limit that closed, 1 a surface's
event that opened, 2 a divergence that opened) and the detector's place.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from overplot.compare.batch_events import span_runs
from overplot.compare.detection import burst_threshold, demand_watch
from overplot.compare.detectors import Event, on_position_limit, position_limit
from overplot.compare.saturation import PositionNoise, rate_detail
from overplot.lti.card import SurfaceLimits
from overplot.lti.statespace import FloatArray

Found = tuple[int, int, int, int, Event]  # segment, tick in it, phase, detector, event


class _Flight:
    """A flight's ticks cut in segments (``starts``: each one's first tick)."""

    def __init__(self, ticks: FloatArray, starts: Sequence[int]) -> None:
        self.ticks = ticks
        self.starts = np.asarray(starts, dtype=np.int64)
        self.ends = np.append(self.starts[1:], ticks.size)

    def segment(self, i: int) -> int:
        return int(np.searchsorted(self.starts, i, side="right")) - 1


def surface_events(
    limits: Mapping[str, SurfaceLimits],
    dt_s: float,
    ticks: FloatArray,
    measured: Mapping[str, FloatArray],
    predicted: Mapping[str, Mapping[str, FloatArray]],
    starts: Sequence[int],
    trims: Sequence[Mapping[str, float]],
    noise: Sequence[Mapping[str, PositionNoise]],
) -> list[Found]:
    """The surfaces' events of every segment of a flight (first ticks ``starts``, each with its
    trim and its surfaces' trim-window noise), keyed in the live order (``ordered``)."""
    flight = _Flight(ticks, starts)
    found: list[Found] = []
    for sub, (surface, lim) in enumerate(limits.items()):
        x = measured.get(surface)
        if x is None:
            continue
        thresholds = [burst_threshold(lim, n.get(surface, PositionNoise()), dt_s) for n in noise]
        if any(h is not None for h in thresholds):
            for k, at, event, delivered in _bursts(flight, x, thresholds, surface, lim):
                if at < 0:  # opened
                    found.append((k, -at - 1, 1, sub, event))
                    continue
                demands = _demands(lim, dt_s, flight, predicted, trims, event, k, at, delivered)
                found += [(k, at, 0, sub, d) for d in demands]
    base = len(limits)
    for sub, (surface, lim) in enumerate(limits.items(), start=base):
        x = measured.get(surface)
        if x is None:
            continue
        detector = position_limit(surface, lim, dt_s=dt_s)
        stopped = np.asarray(on_position_limit(x, lim), dtype=bool)
        for i, last, close, event in span_runs(detector, ticks, stopped, starts):
            k = flight.segment(i)
            a = int(flight.starts[k])
            found.append((k, i - a, 1, sub, event))
            at = (close if close >= 0 else int(flight.ends[k])) - a  # finished: the end
            demands = _demands(lim, dt_s, flight, predicted, trims, event, k, at, float(x[last]))
            found += [(k, at, 0, sub, d) for d in demands]
    return found


def ordered(
    found: list[Found], diverged: Sequence[tuple[int, int, Event]], starts: Sequence[int]
) -> list[Event]:
    """The events of a flight in the live list's order: ``found`` (the surfaces') and the
    divergences' (``flight_divergences``': the tick over the flight, the detector's place)."""
    first = np.asarray(starts, dtype=np.int64)
    segment = np.searchsorted(first, [i for i, _, _ in diverged], side="right") - 1
    every = found + [
        (k, i - int(first[k]), 2, sub, event)
        for k, (i, sub, event) in zip(segment.tolist(), diverged, strict=True)
    ]
    every.sort(key=lambda f: f[:4])  # stable: one key's events in the order they were found
    return [f[4] for f in every]


def _bursts(
    flight: _Flight,
    x: FloatArray,
    thresholds: Sequence[float | None],
    surface: str,
    lim: SurfaceLimits,
) -> list[tuple[int, int, Event, float]]:
    """A surface's rate saturations: (segment, tick, event, delivered rate) as each opens
    (tick ``-1 - tick``) and closes (its tick in the segment; the segment's size: its end)."""
    ticks, starts, ends = flight.ticks, flight.starts, flight.ends
    size = x.size
    threshold = np.repeat([math.nan if h is None else h for h in thresholds], ends - starts)
    d = np.full(size, math.nan)
    d[1:] = x[1:] - x[:-1]
    with np.errstate(invalid="ignore"):
        on = np.isfinite(d) & np.isfinite(threshold) & (np.abs(d) >= threshold)
    on[starts] = False  # a reset: no difference across a segment's first tick
    at = np.flatnonzero(on)
    if at.size < 2:
        return []
    up = d[at] > 0
    new = np.concatenate(([True], (np.diff(at) > 1) | (up[1:] != up[:-1])))
    first = np.flatnonzero(new)
    last = np.append(first[1:] - 1, at.size - 1)
    out: list[tuple[int, int, Event, float]] = []
    detail = rate_detail(lim)
    for f, g in zip(first.tolist(), last.tolist(), strict=True):
        if g == f:  # one difference on the limit: not a saturation
            continue
        i0, i1, i9 = int(at[f]), int(at[f + 1]), int(at[g])
        k = flight.segment(i0)
        a = int(starts[k])
        t0, t9 = float(ticks[i0 - 1]), float(ticks[i9])
        event = Event("rate_saturation", surface, t0, detail=detail)
        out.append((k, -1 - (i1 - a), event, math.nan))
        event.t_end = t9
        delivered = sum(abs(v) for v in d[i0 : i9 + 1].tolist()) / (t9 - t0)
        out.append((k, i9 + 1 - a, event, delivered))  # the segment's size at its end
    return out


def _demands(
    lim: SurfaceLimits,
    dt_s: float,
    flight: _Flight,
    predicted: Mapping[str, Mapping[str, FloatArray]],
    trims: Sequence[Mapping[str, float]],
    event: Event,
    k: int,
    at: int,
    delivered: float,
) -> list[Event]:
    """The demand events of a limit's ``event`` closed at tick ``at`` of segment ``k``
    (``Detection._closed``): each prediction of the surface over the event's span."""
    surface = event.channel
    rate = event.kind == "rate_saturation"
    kind = "demanded_rate" if rate else "demanded_travel"
    a, end = int(flight.starts[k]), int(flight.ends[k])
    ticks = flight.ticks[a:end]
    lo = event.t_start - dt_s - 1e-9
    hi = (event.t_end if event.t_end is not None else event.t_start) + dt_s + 1e-9
    # the segment's ticks are in order: the span's by bisection, up to the closing tick
    i0 = int(np.searchsorted(ticks, lo, side="left"))
    i1 = min(int(np.searchsorted(ticks, hi, side="right")), at + 1)
    if i1 <= i0:
        return []
    span = slice(a + i0, a + i1)
    times = ticks[i0:i1].tolist()
    name = surface.removesuffix("_deg") + "_rate_dps" if rate else surface
    out = []
    for source, values in predicted.items():
        if name not in values:
            continue
        asked = values[name][span]
        if not rate:
            asked = trims[k].get(surface, 0.0) + asked
        keep = np.isfinite(asked)
        pairs = zip(np.asarray(times)[keep].tolist(), asked[keep].tolist(), strict=True)
        watch = demand_watch(kind, surface, source, lim, dt_s)
        if (demand := watch.judge(event, pairs, delivered)) is not None:
            out.append(demand)
    return out
