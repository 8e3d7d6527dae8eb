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
    on_rate_limit,
    position_limit,
    rate_saturation,
)
from overplot.compare.rates import SlopeEstimator
from overplot.lti.card import SurfaceLimits, Tolerance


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
        self.reset()

    @property
    def rate_surfaces(self) -> tuple[str, ...]:
        """The surfaces whose rates are estimated (those with limits on a card)."""
        return tuple(self.limits)

    def reset(self) -> None:
        """Every detector from scratch (a new initialize, a new stream)."""
        dt = self.dt_s
        self._rate_estimators = {s: SlopeEstimator(dt_s=dt) for s in self.limits}
        self._rate_detectors = {
            s: d for s, lim in self.limits.items() if (d := rate_saturation(s, lim, dt_s=dt))
        }
        self._position_detectors = {
            s: position_limit(s, lim, dt_s=dt) for s, lim in self.limits.items()
        }
        self._reset_divergence()

    def _reset_divergence(self) -> None:
        """The divergence detectors: a band per predicted channel with a tolerance, a
        detector per source and channel."""
        self._bands = {c: ToleranceBand(t) for c, t in self._tolerances.items()}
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
        self, tick: float, measured: Mapping[str, float], events: list[Event]
    ) -> dict[str, float]:
        """The surfaces' rates (``rate_delay_s`` late) and their limits at ``tick``; the
        events opened are appended to ``events``."""
        rates = {
            s: estimator.update(measured[s])
            for s, estimator in self._rate_estimators.items()
            if s in measured
        }
        found: list[Event | None] = []
        for surface, detector in self._rate_detectors.items():
            rate = rates.get(surface, math.nan)
            saturated = math.isfinite(rate) and on_rate_limit(rate, self.limits[surface])
            # The slope stands for the middle of its window: date the event there.
            found.append(detector.update(tick - self.rate_delay_s, saturated))
        for surface, detector in self._position_detectors.items():
            if surface in measured:
                stopped = on_position_limit(measured[surface], self.limits[surface])
                found.append(detector.update(tick, stopped))
        _keep(found, events)
        return rates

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

    def finish(self) -> None:
        """Close every open event at the last time its condition held."""
        detectors = [
            *self._rate_detectors.values(),
            *self._position_detectors.values(),
            *self._divergence.values(),
        ]
        for detector in detectors:
            detector.finish()


def _keep(found: list[Event | None], events: list[Event]) -> None:
    """The events that opened (a closing one is already in ``events``, now with its end)."""
    events.extend(e for e in found if e is not None and e.t_end is None)
