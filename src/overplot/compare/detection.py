"""Detection: where flight and prediction part, tick by tick.

The session owns one ``Detection`` and feeds it twice a tick: the measured surfaces first
(their rates, the rate saturation and position limit detectors: the aircraft against its
card's limits), then, after the maneuver lifecycle has restarted the bands of a maneuver that
starts, each prediction against its channel's tolerance band (divergence). Each returns the
events it opened; ``finish`` closes every one still open (an initialize, a new stream, the
end of data).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from overplot.channels import SURFACES
from overplot.compare.detectors import (
    Event,
    SpanDetector,
    ToleranceBand,
    divergence,
    on_position_limit,
    position_limit,
)
from overplot.compare.rates import SlopeEstimator
from overplot.compare.saturation import (
    BurstDetector,
    DemandWatch,
    PositionNoise,
    limit_step_threshold,
)
from overplot.lti.card import SurfaceLimits, Tolerance
from overplot.telemetry.frame import Frame


class Detection:
    """The detectors of one session, from one initialize (or stream) to the next."""

    def __init__(
        self,
        limits: Mapping[str, SurfaceLimits],
        tolerances: Mapping[str, Tolerance],
        *,
        channels: Sequence[str],
        sources: Sequence[str],
        dt_s: float,
        divergence_hold_s: float,
    ) -> None:
        self.dt_s = dt_s
        self.limits = {s: lim for s, lim in limits.items() if s in SURFACES}
        self.rate_delay_s = SlopeEstimator(dt_s=dt_s).delay_s
        self._tolerances = {c: t for c, t in tolerances.items() if c in channels}
        self._sources = tuple(sources)
        self._divergence_hold_s = divergence_hold_s
        self.reset({})

    @property
    def rate_surfaces(self) -> tuple[str, ...]:
        """The surfaces whose rates are estimated (those with limits on a card)."""
        return tuple(self.limits)

    def reset(
        self,
        trim: Mapping[str, float],
        noise: Mapping[str, PositionNoise] | None = None,
        channel_noise: Mapping[str, float] | None = None,
    ) -> None:
        """Every detector from scratch (a new initialize, a new stream). ``noise``: each
        surface position's measurement (``PositionNoise.of`` the trim window; none: exact),
        which sets the rate saturation's margin; ``channel_noise``: each channel's noise rms
        in the trim window (``noise.noise_rms``), which widens its divergence band;
        ``trim``: where the predicted positions, perturbations, stand."""
        dt = self.dt_s
        self._trim = dict(trim)
        self._channel_noise = dict(channel_noise or {})
        self._rate_estimators = {s: SlopeEstimator(dt_s=dt) for s in self.limits}
        self._rate_detectors, self._position_detectors = surface_detectors(
            self.limits, noise or {}, dt
        )
        self._stopped_at = dict.fromkeys(self.limits, math.nan)
        # the predicted rate of each surface: elevator_deg -> elevator_rate_dps
        self._rate_names = {s: s.removesuffix("_deg") + "_rate_dps" for s in self.limits}
        self._demands: dict[tuple[str, str, str], DemandWatch] = {}  # kind, surface, source
        self._reset_divergence()

    def _reset_divergence(self) -> None:
        """The divergence detectors: a band per predicted channel with a tolerance, a
        detector per source and channel."""
        self._bands = {
            c: ToleranceBand(t, self._channel_noise.get(c, math.nan))
            for c, t in self._tolerances.items()
        }
        self._divergence: dict[tuple[str, str], SpanDetector] = {
            (source, c): divergence(c, source, hold_s=self._divergence_hold_s, dt_s=self.dt_s)
            for source in self._sources
            for c in self._bands
        }

    def restart_bands(self) -> None:
        """A maneuver starts: its bands are its own from its first tick."""
        for band in self._bands.values():
            band.reset()

    # -- per tick --------------------------------------------------------------------------
    def surfaces(
        self,
        tick: float,
        measured: Mapping[str, float],
        predicted: Mapping[str, Mapping[str, float]],
        events: list[Event],
    ) -> dict[str, float]:
        """The surfaces' rates (``rate_delay_s`` late, for display) and their limits at
        ``tick``, and what the predictions asked of them; the events opened are appended to
        ``events``, and a demand event when a limit's event closes."""
        rates = {
            s: estimator.update(measured[s])
            for s, estimator in self._rate_estimators.items()
            if s in measured
        }
        self._note_demands(tick, predicted)
        found: list[Event | None] = []
        for surface, burst in self._rate_detectors.items():
            if surface in measured:
                event = burst.update(tick, measured[surface])
                found.append(event)
                self._closed(event, ("demanded_rate", surface), burst.delivered_dps, events)
        for surface, detector in self._position_detectors.items():
            if surface in measured:
                stopped = on_position_limit(measured[surface], self.limits[surface])
                if stopped:
                    self._stopped_at[surface] = measured[surface]
                event = detector.update(tick, stopped)
                found.append(event)
                delivered = self._stopped_at[surface]
                self._closed(event, ("demanded_travel", surface), delivered, events)
        _keep(found, events)
        return rates

    def _watch(self, kind: str, surface: str, source: str) -> DemandWatch:
        """What ``source`` asks of ``surface`` (a demand of ``kind``), made when first asked."""
        watch = self._demands.get((kind, surface, source))
        if watch is None:
            watch = demand_watch(kind, surface, source, self.limits[surface], self.dt_s)
            self._demands[(kind, surface, source)] = watch
        return watch

    def _note_demands(self, tick: float, predicted: Mapping[str, Mapping[str, float]]) -> None:
        """Each prediction of a surface's position (a perturbation from the trim) and rate,
        held against the surface's open limit event."""
        for source, values in predicted.items():
            for surface, rate_name in self._rate_names.items():
                position = values.get(surface)
                if position is None:
                    continue
                stop = self._position_detectors[surface].open_event
                self._watch("demanded_travel", surface, source).note(
                    tick, self._trim.get(surface, 0.0) + position, stop.t_start if stop else None
                )
                burst = self._rate_detectors.get(surface)
                if burst is not None and (rate := values.get(rate_name)) is not None:
                    since = burst.open.t_start if burst.open else None
                    self._watch("demanded_rate", surface, source).note(tick, rate, since)

    def _closed(
        self, event: Event | None, key: tuple[str, str], delivered: float, events: list[Event]
    ) -> None:
        """A limit's event that closed: the demand events of the predictions past it."""
        if event is None or event.t_end is None:
            return
        for (kind, surface, _), watch in self._demands.items():
            if (kind, surface) == key and (demand := watch.closed(event, delivered)):
                events.append(demand)

    def diverge(
        self,
        tick: float,
        delta: Mapping[str, float],
        predicted: Mapping[str, Mapping[str, float]],
        events: list[Event],
    ) -> dict[str, float]:
        """Each prediction against its channel's band; returns the bands' half-widths."""
        found: list[Event | None] = []
        widths: dict[str, float] = {}
        for channel, band in self._bands.items():
            if channel not in delta:
                continue
            width = widths[channel] = band.width(delta[channel])
            for source, values in predicted.items():
                if channel in values:
                    outside = abs(delta[channel] - values[channel]) > width
                    found.append(self._divergence[(source, channel)].update(tick, outside))
        _keep(found, events)
        return widths

    def finish(self, events: list[Event]) -> None:
        """Close every open event at the last time its condition held (and append the
        demand events of the limits' events so closed to ``events``)."""
        for surface, burst in self._rate_detectors.items():
            closed = burst.finish()
            self._closed(closed, ("demanded_rate", surface), burst.delivered_dps, events)
        for surface, detector in self._position_detectors.items():
            closed = detector.finish()
            delivered = self._stopped_at[surface]
            self._closed(closed, ("demanded_travel", surface), delivered, events)
        for divergence_detector in self._divergence.values():
            divergence_detector.finish()


def demand_watch(
    kind: str, surface: str, source: str, lim: SurfaceLimits, dt_s: float
) -> DemandWatch:
    """What ``source`` asks of ``surface``: its rate against the rate limit either way
    (``demanded_rate``), or its position against the travel (``demanded_travel``)."""
    rate = kind == "demanded_rate" and lim.rate_dps is not None
    lo, hi = (-lim.rate_dps, lim.rate_dps) if rate and lim.rate_dps else (lim.min, lim.max)
    unit = "deg/s" if rate else "deg"
    return DemandWatch(kind, surface, source, lo=lo, hi=hi, unit=unit, dt_s=dt_s)


def _keep(found: list[Event | None], events: list[Event]) -> None:
    """The events that opened (a closing one is already in ``events``, now with its end)."""
    events.extend(e for e in found if e is not None and e.t_end is None)


def surface_detectors(
    limits: Mapping[str, SurfaceLimits], noise: Mapping[str, PositionNoise], dt_s: float
) -> tuple[dict[str, BurstDetector], dict[str, SpanDetector]]:
    """Fresh surface detectors: a rate saturation's where the limit step is outside the
    surface's measured ``noise`` (``limit_step_threshold``), a position limit's on each."""
    bursts: dict[str, BurstDetector] = {}
    for s, lim in limits.items():
        if threshold := burst_threshold(lim, noise.get(s, PositionNoise()), dt_s):
            bursts[s] = BurstDetector(s, lim, threshold=threshold, dt_s=dt_s)
    return bursts, {s: position_limit(s, lim, dt_s=dt_s) for s, lim in limits.items()}


def burst_threshold(lim: SurfaceLimits, noise: PositionNoise, dt_s: float) -> float | None:
    """The rate saturation detector's threshold on a surface with ``noise`` (None: it has no
    rate saturation detector, no rate limit or one within the noise)."""
    if lim.rate_dps is None:
        return None
    return limit_step_threshold(lim.rate_dps, dt_s, noise) or None


def surface_noise(span: Sequence[Frame], surfaces: Sequence[str]) -> dict[str, PositionNoise]:
    """Each surface position's measurement on the frames of a trim window."""
    return {
        s: PositionNoise.of(
            [float(f.values[f.schema.index(s)]) for f in span if s in f.schema.names]
        )
        for s in surfaces
    }
