"""The batch path's surface detectors over a whole flight at once: the live rate saturation
(``saturation.BurstDetector``) and position limit (``detectors.position_limit``) rules, with
the demand events of the limits' events (``DemandWatch.judge``), over every segment together
instead of detectors set up and fed per segment.

A rate saturation is ``BurstDetector.update`` over every sample (``burst_walk``, compiled): a
fresh detector at each initialize, with the threshold its segment's trim-window noise allows
(``detection.burst_threshold``; none: no detector in that segment). A position limit is a
span detector's over the ticks on the travel (``batch_events.span_runs``, reset at each
segment).

Each event is keyed as the live session lists it: its segment, the tick (in the segment; its
size for the end), the phase (0 the demand events of a limit that closed, 1 a surface's
event that opened, 2 a divergence that opened) and the detector's place.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from overplot.aircraft.compiled import compiled
from overplot.compare.batch_events import IntArray, span_runs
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
    ticks, starts = flight.ticks, flight.starts
    limit = np.array([math.nan if h is None else h for h in thresholds])
    opened, first, last, closed, delivered = burst_walk(ticks, x, starts, limit)
    out: list[tuple[int, int, Event, float]] = []
    detail = rate_detail(lim)
    for i, f, g, c, rate in zip(
        opened.tolist(), first.tolist(), last.tolist(), closed.tolist(), delivered.tolist(),
        strict=True,
    ):  # fmt: skip
        k = flight.segment(i)
        a = int(starts[k])
        event = Event("rate_saturation", surface, float(ticks[f]), detail=detail)
        out.append((k, -1 - (i - a), event, math.nan))
        event.t_end = float(ticks[g])
        out.append((k, c - a, event, rate))
    return out


@compiled
def burst_walk(
    ticks: FloatArray, x: FloatArray, starts: IntArray, thresholds: FloatArray
) -> tuple[IntArray, IntArray, IntArray, IntArray, FloatArray]:
    """``BurstDetector.update`` of every sample of ``x``, a fresh detector at each segment's
    first tick (``starts``) with its threshold (NaN: none), finished at each segment's end:
    each saturation's opening tick, its first and last samples, its closing tick (a segment's
    end: by ``finish``) and the rate delivered (the differences' sizes summed in order, as the live
    detector sums them, over the saturation's time)."""
    size = x.size
    opened = np.empty(size, dtype=np.int64)
    first = np.empty(size, dtype=np.int64)
    last = np.empty(size, dtype=np.int64)
    closed = np.empty(size, dtype=np.int64)
    delivered = np.empty(size)
    count, k = 0, -1
    threshold = math.nan
    run, run_first, run_last, total, up, is_open = 0, 0, 0, 0.0, False, False
    for i in range(size + 1):
        restart = i == size or (k + 1 < starts.size and starts[k + 1] == i)
        on, d = False, 0.0
        if not restart and math.isfinite(threshold):  # a difference on the limit step
            d = x[i] - x[i - 1]
            on = math.isfinite(x[i]) and math.isfinite(x[i - 1]) and not abs(d) < threshold
        if restart or not on or (run and (d > 0) != up):  # the run ends (the other way: a new)
            if is_open:  # its saturation closes here, or by ``finish`` at a reset
                last[count - 1], closed[count - 1] = run_last, i  # at a reset: the end
                delivered[count - 1] = total / (ticks[run_last] - ticks[run_first])
                is_open = False
            run, total = 0, 0.0
        if restart:
            if i == size:
                break
            while k + 1 < starts.size and starts[k + 1] == i:  # past any empty segment
                k += 1
            threshold = thresholds[k]
        if not on:
            continue
        if not run:
            run_first, up = i - 1, d > 0
        run += 1
        total += abs(d)
        run_last = i
        if not is_open and run >= 2:
            opened[count], first[count] = i, run_first
            count += 1
            is_open = True
    keep = slice(0, count)
    return (
        opened[keep].copy(), first[keep].copy(), last[keep].copy(), closed[keep].copy(),
        delivered[keep].copy(),
    )  # fmt: skip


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
    times = ticks[i0:i1]
    name = surface.removesuffix("_deg") + "_rate_dps" if rate else surface
    out = []
    for source, values in predicted.items():
        if name not in values:
            continue
        asked = values[name][span]
        if not rate:
            asked = trims[k].get(surface, 0.0) + asked
        keep = np.isfinite(asked)
        pairs = zip(times[keep].tolist(), asked[keep].tolist(), strict=True)
        watch = demand_watch(kind, surface, source, lim, dt_s)
        if (demand := watch.judge(event, pairs, delivered)) is not None:
            out.append(demand)
    return out
