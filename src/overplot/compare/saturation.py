"""Rate saturation from the position differences themselves, and what the model demanded.

A surface on its rate limit moves ``rate_limit * dt`` a sample. Two consecutive first
differences at that step, in the same direction, are a rate saturation, timed to one sample:
it starts at the first sample of the first such difference and ends at the last sample of
the last. A smoothed slope (``compare.rates``, what the page and the hard copy draw) spreads
a three-sample burst over five samples and misses it.

The margin is the measurement's, not a fixed fraction: a quantized difference is off its true
value by up to one step ``lsb``, and the noise of a difference of two samples is
``sqrt(2) sigma``. A difference counts as on the limit when it is within
``lsb + RATE_NOISE_K sqrt(2) sigma`` of the limit step, and never closer than
``MIN_RATE_MARGIN`` of it (the card's limit is a nominal number). Where that margin would be
``MAX_RATE_MARGIN`` of the step or more, the limit is within the noise: no rate saturation is
called on that surface at all. ``sigma`` and ``lsb`` are measured at initialize, on the trim
window (``PositionNoise.of``).

Demanded against delivered (the paper's reading of its Fig. 6): when a prediction of the
surface's rate (or position) goes past the card's limit while the measured surface sits on
it, ``DemandWatch`` says so, with both numbers.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from overplot.compare.detectors import Event
from overplot.lti.card import SurfaceLimits
from overplot.lti.statespace import FloatArray

# The events of a prediction past a limit the measured surface sat on: over the limit's own
# event's span, which is shaded already; their words are what they add.
DEMAND_KINDS = ("demanded_rate", "demanded_travel")
RATE_NOISE_K = 5.0  # sigmas of a difference's noise: 5 sigma, twice per saturation, is never
MIN_RATE_MARGIN = 0.02
MAX_RATE_MARGIN = 0.5


@dataclass(frozen=True)
class PositionNoise:
    """A surface position's measurement: white noise ``sigma`` and quantization step
    ``lsb``, in the position's unit (0: none seen)."""

    sigma: float = 0.0
    lsb: float = 0.0

    @classmethod
    def of(cls, samples: Sequence[float]) -> PositionNoise:
        """Measured on quiet samples (the trim window): the differences' spread over
        ``sqrt(2)``, and the smallest difference that is not zero (quantized values differ by
        whole steps)."""
        x = np.asarray([v for v in samples if math.isfinite(v)], dtype=float)
        if x.size < 3:
            return cls()
        d = np.diff(x)
        steps = np.abs(d[np.abs(d) > 1e-12])
        return cls(float(np.std(d) / math.sqrt(2.0)), float(steps.min()) if steps.size else 0.0)

    @classmethod
    def rows(cls, windows: FloatArray) -> list[PositionNoise]:
        """``of`` each row of ``windows`` (rows, samples), the rows without a NaN at once:
        ``np.std`` of a row's differences reduces it as of one trace (the same sums), the
        smallest step the least nonzero difference."""
        x = np.asarray(windows, dtype=np.float64)
        whole: list[bool] = np.all(np.isfinite(x), axis=1).tolist()
        out = [cls() if whole[k] else cls.of(x[k].tolist()) for k in range(x.shape[0])]
        kept = [k for k, w in enumerate(whole) if w]
        if x.shape[1] < 3 or not kept:
            return out
        d = np.diff(x[kept], axis=1)
        sigma = np.std(d, axis=1) / math.sqrt(2.0)
        size = np.abs(d)
        least = np.where(size > 1e-12, size, np.inf).min(axis=1)
        lsb = np.where(np.isfinite(least), least, 0.0)
        for k, a, b in zip(kept, sigma.tolist(), lsb.tolist(), strict=True):
            out[k] = cls(a, b)
        return out


def limit_step_threshold(rate_limit_dps: float, dt_s: float, noise: PositionNoise) -> float | None:
    """The smallest first difference that counts as on the rate limit; None when the limit
    step is within the noise."""
    step = rate_limit_dps * dt_s
    margin = max(noise.lsb + RATE_NOISE_K * math.sqrt(2.0) * noise.sigma, MIN_RATE_MARGIN * step)
    if margin >= MAX_RATE_MARGIN * step:
        return None
    return step - margin


def rate_detail(limits: SurfaceLimits) -> str:
    """A rate saturation event's words: the limit it sat on."""
    return f"rate limit {limits.rate_dps:g} deg/s"


class BurstDetector:
    """Rate saturation of one surface from its position's first differences."""

    def __init__(self, surface: str, limits: SurfaceLimits, *, threshold: float, dt_s: float):
        self.surface = surface
        self.threshold = threshold
        self.dt_s = dt_s
        self.detail = rate_detail(limits)
        self._last: tuple[float, float] | None = None  # (t, x) of the previous sample
        # the differences on the limit in a row: (t of their first sample, of their last, Δx)
        self._run: list[tuple[float, float, float]] = []
        self.open: Event | None = None
        self.delivered_dps = math.nan  # the measured rate over the last saturation closed

    def update(self, t_s: float, position: float) -> Event | None:
        """Feed a sample; returns an event when one opens or closes."""
        last, self._last = self._last, (t_s, position)
        if last is None or not (math.isfinite(position) and math.isfinite(last[1])):
            return self._end()
        d = position - last[1]
        if abs(d) < self.threshold:
            return self._end()
        if self._run and (d > 0) != (self._run[0][2] > 0):  # the other way: a new run
            closed = self._end()
            self._run = [(last[0], t_s, d)]
            return closed
        self._run.append((last[0], t_s, d))
        if self.open is None and len(self._run) >= 2:
            self.open = Event("rate_saturation", self.surface, self._run[0][0], detail=self.detail)
            return self.open
        return None

    def _end(self) -> Event | None:
        run, self._run = self._run, []
        if self.open is None:
            return None
        closed, self.open = self.open, None
        closed.t_end = run[-1][1]
        self.delivered_dps = sum(abs(d) for _, _, d in run) / (run[-1][1] - run[0][0])
        return closed

    def finish(self) -> Event | None:
        """End of data: close an open event at the last sample on the limit."""
        return self._end()


class DemandWatch:
    """What one prediction asked of one surface, sample by sample; when a limit's event
    closes, an event if it asked for more than the limit over that span (a sample either
    side: the measured span is timed to a sample).

    ``kind`` is ``demanded_rate`` (the prediction's rate, deg/s, against ``lo`` .. ``hi``, the
    rate limit either way) or ``demanded_travel`` (its position against the travel)."""

    def __init__(
        self, kind: str, surface: str, source: str, *, lo: float, hi: float, unit: str, dt_s: float
    ) -> None:
        self.kind, self.surface, self.source, self.unit = kind, surface, source, unit
        self.lo, self.hi, self.dt_s = lo, hi, dt_s
        self._asked: deque[tuple[float, float]] = deque()

    def note(self, t_s: float, demanded: float, since_s: float | None) -> None:
        """The demand at ``t_s``; kept back to ``since_s`` (an open event's start), or a few
        samples when no event is open."""
        if math.isfinite(demanded):
            self._asked.append((t_s, demanded))
        start = (t_s - 4 * self.dt_s) if since_s is None else since_s - self.dt_s
        while self._asked and self._asked[0][0] < start - 1e-9:
            self._asked.popleft()

    def closed(self, event: Event, delivered: float) -> Event | None:
        """The limit's ``event`` has closed: a demand event over its span if the prediction
        went past the limit."""
        return self.judge(event, self._asked, delivered)

    def judge(
        self, event: Event, asked: Iterable[tuple[float, float]], delivered: float
    ) -> Event | None:
        """``closed`` with the demands ``asked`` (time, finite value, in time order) given:
        the batch path's, over the limit event's span of a whole flight's arrays."""
        t0, t1 = event.t_start - self.dt_s - 1e-9, (event.t_end or event.t_start) + self.dt_s
        past = [v for t, v in asked if t0 <= t <= t1 + 1e-9 and (v > self.hi or v < self.lo)]
        if not past:
            return None
        peak = max(past, key=abs)
        name = self.surface.removesuffix("_deg")
        rate = self.kind == "demanded_rate"  # a rate either way: its size
        shown, gave = (abs(peak), abs(delivered)) if rate else (peak, delivered)
        return Event(
            self.kind,
            self.surface,
            event.t_start,
            event.t_end,
            detail=f"{name}: the {self.source} model demanded {shown:.0f} {self.unit}, "
            f"the actuator gave {gave:.0f}",
        )
