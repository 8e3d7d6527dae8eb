"""Detectors: where flight and prediction part, timed.

Each detector watches one condition on one channel and turns it into events with a start and
an end time. A condition must hold for ``hold_s`` before it counts (one noisy frame is not a
saturation), and gaps shorter than ``bridge_s`` are bridged (an actuator chattering on its
limit is one saturation, not five). The start is backdated to when the condition first held.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from overplot.compare.noise import widened
from overplot.lti.card import SurfaceLimits, Tolerance

POSITION_MARGIN_DEG = 0.2
# A residual must stay outside its band this long to count: ten frames at 40 Hz, so one
# spiking sample (the paper's noisy sideslip) is not a divergence, a rap's pitch-rate miss is.
DIVERGENCE_HOLD_S = 0.25


@dataclass
class Event:
    """A detected condition: ``t_end`` is None while it lasts."""

    # rate_saturation | position_limit | demanded_rate | demanded_travel | divergence | stale
    # | dropout
    kind: str
    channel: str
    t_start: float
    t_end: float | None = None
    detail: str = ""

    def to_dict(self) -> dict[str, object]:
        return {
            "kind": self.kind,
            "channel": self.channel,
            "t_start": self.t_start,
            "t_end": self.t_end,
            "detail": self.detail,
        }


@dataclass
class SpanDetector:
    """A condition held for ``hold_s``, with gaps up to ``bridge_s`` merged, as events."""

    kind: str
    channel: str
    hold_s: float
    bridge_s: float
    detail: str = ""
    _first_true: float | None = field(default=None, repr=False)
    _last_true: float | None = field(default=None, repr=False)
    _open: Event | None = field(default=None, repr=False)

    @property
    def open_event(self) -> Event | None:
        """The event open now, if any."""
        return self._open

    def update(self, t_s: float, active: bool) -> Event | None:
        """Feed the condition at ``t_s``; returns an event when one opens or closes."""
        if active:
            if self._first_true is None or (
                self._last_true is not None and t_s - self._last_true > self.bridge_s
            ):
                self._first_true = t_s
            self._last_true = t_s
            if self._open is None and t_s - self._first_true >= self.hold_s - 1e-9:
                self._open = Event(self.kind, self.channel, self._first_true, detail=self.detail)
                return self._open
            return None
        if self._last_true is not None and t_s - self._last_true > self.bridge_s:
            self._first_true = None
            if self._open is not None:
                closed, self._open = self._open, None
                closed.t_end = self._last_true
                return closed
        return None

    def finish(self) -> Event | None:
        """Close an open event at the last time its condition held (end of data)."""
        if self._open is None:
            return None
        closed, self._open = self._open, None
        closed.t_end = self._last_true
        return closed


def position_limit(surface: str, limits: SurfaceLimits, *, dt_s: float) -> SpanDetector:
    return SpanDetector(
        "position_limit",
        surface,
        hold_s=dt_s,
        bridge_s=2 * dt_s,
        detail=f"limits {limits.min:g} .. {limits.max:g}",
    )


def on_position_limit(position: Any, limits: SurfaceLimits) -> Any:
    """Whether a surface sits on its travel (a position, or an array of them)."""
    return (position >= limits.max - POSITION_MARGIN_DEG) | (
        position <= limits.min + POSITION_MARGIN_DEG
    )


@dataclass
class ToleranceBand:
    """A channel's live tolerance band: the less restrictive of the absolute tolerance and
    the relative one times the largest measured magnitude so far in the maneuver, widened by
    the channel's measured noise (``noise`` rms, from the trim window; ``compare.noise.
    widened``, the rule the verdicts use), so that noise is never taken for a divergence."""

    tolerance: Tolerance
    noise: float = math.nan  # no estimate: the card's band alone
    peak: float = 0.0

    def reset(self) -> None:
        self.peak = 0.0

    def width(self, measured: float) -> float:
        if math.isfinite(measured):
            self.peak = max(self.peak, abs(measured))
        return widened(max(self.tolerance.abs, self.tolerance.rel * self.peak), self.noise)


def divergence(
    channel: str, source: str, *, hold_s: float = DIVERGENCE_HOLD_S, dt_s: float
) -> SpanDetector:
    """Divergence: the residual of one prediction outside the tolerance band for ``hold_s``."""
    return SpanDetector("divergence", channel, hold_s=hold_s, bridge_s=2 * dt_s, detail=source)
