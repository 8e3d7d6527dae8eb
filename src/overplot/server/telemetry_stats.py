"""The telemetry half of the server's status: frames accepted, rejected by reason, dropped,
frame rate and data age, from the receivers' counters and the frames the engine consumed.

A receiver's counters mix three things (see ``telemetry.receiver`` and the decoders):
what it did (``datagrams``, ``frames``, ``announcements``, ...), what it refused (every other
reason: ``truncated``, ``unknown_schema``, ``out_of_order``, ``rate_limited``, ...) and what
the network lost (``missing``: gaps in the sequence numbers). The status reports the
refusals by reason and the losses as dropped, with the frames the display's own subscription
to the data pool lost when the engine fell behind.

The frame rate and the data age are of the frames the engine took (``arrived``), not of those
it refused: a source whose every frame is refused is stale. A new stream (the source's time
went back, ``telemetry.continuity``) is counted (``new_streams``) and the last one described
(``stream``).
"""

from __future__ import annotations

import time
from collections import Counter, deque
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from overplot.telemetry.continuity import StreamBreak

# Counters that are not refusals: activity, bookkeeping, or values marked missing in a
# frame that was itself accepted.
NOT_REFUSALS = frozenset(
    {
        "datagrams",
        "frames",
        "announcements",
        "schema_changes",
        "restarts",
        "resyncs",
        "missing",
        "nan_values",
        "inf_values",
        "senders_forgotten",
        "schemas_forgotten",
        "setup_changes",
        "time_packets",
        "events_skipped",
        "index_skipped",
        "unsupported_skipped",
        "undescribed_skipped",
    }
)
STALE_PERIODS = 3  # no frame for more than this many frame periods: the data is stale
RATE_WINDOW_S = 2.0


@dataclass(frozen=True)
class Source:
    """A telemetry input the status reports on: a name, where it listens, its counters."""

    name: str
    address: str
    counters: Callable[[], Mapping[str, int]]


class TelemetryStats:
    """Arrivals of frames at the display's engine, and the sources' counters.

    Parameters
    ----------
    nominal_period_s
        The frame period to judge staleness by until a rate has been measured (the
        models' ``dt_s``), s.
    clock
        Monotonic time, s (injectable for tests).
    """

    def __init__(
        self, *, nominal_period_s: float = 0.025, clock: Callable[[], float] = time.monotonic
    ) -> None:
        self.nominal_period_s = nominal_period_s
        self.sources: list[Source] = []
        self.accepted = 0
        self.new_streams = 0
        self.refusals: Counter[str] = Counter()  # judged by the display, no engine running
        self._stream: tuple[StreamBreak, float] | None = None  # the last new stream, and when
        self._clock = clock
        self._arrivals: deque[float] = deque(maxlen=4096)
        self._last: float | None = None

    def add_source(self, source: Source) -> None:
        self.sources.append(source)

    def arrived(self) -> None:
        """One frame was taken now (by the engine, or by the display with no test point)."""
        now = self._clock()
        self.accepted += 1
        self._arrivals.append(now)
        self._last = now

    def refused(self, reason: str) -> None:
        """The display refused a frame (no engine to: ``display_<reason>`` in the status)."""
        self.refusals[reason] += 1

    def new_stream(self, where: StreamBreak) -> None:
        """A new stream began now, at ``where``."""
        self.new_streams += 1
        self._stream = (where, self._clock())

    def frame_rate_hz(self) -> float:
        """Frames a second over the last ``RATE_WINDOW_S`` (0 when none came)."""
        now = self._clock()
        while self._arrivals and now - self._arrivals[0] > RATE_WINDOW_S:
            self._arrivals.popleft()
        n = len(self._arrivals)
        if n < 2:
            return 0.0
        span = self._arrivals[-1] - self._arrivals[0]
        return (n - 1) / span if span > 0 else 0.0

    def data_age_s(self) -> float | None:
        """Seconds since the last frame arrived (None before the first)."""
        return None if self._last is None else self._clock() - self._last

    def period_s(self, rate_hz: float) -> float:
        """The frame period staleness is judged by: measured while frames come, nominal
        otherwise."""
        return 1.0 / rate_hz if rate_hz > 0 else self.nominal_period_s

    def snapshot(
        self, *, subscription_lost: int, engine_rejected: Mapping[str, int]
    ) -> dict[str, Any]:
        """The ``telemetry`` object of the status."""
        rate = self.frame_rate_hz()
        age = self.data_age_s()
        period = self.period_s(rate)
        refused: Counter[str] = Counter()
        missing = 0
        sources = []
        for source in self.sources:
            counters = dict(source.counters())
            sources.append({"name": source.name, "address": source.address, "counters": counters})
            missing += counters.get("missing", 0)
            refused.update({k: v for k, v in counters.items() if k not in NOT_REFUSALS and v})
        refused.update({f"engine_{k}": v for k, v in engine_rejected.items() if v})
        refused.update({f"display_{k}": v for k, v in self.refusals.items() if v})
        dropped = {"network": missing, "display_behind": subscription_lost}
        stream = None
        if self._stream is not None:
            where, at = self._stream
            stream = {
                "t_start_s": where.t_s,
                "previous_t_end_s": where.previous_t_s,
                "age_s": round(self._clock() - at, 3),
            }
        return {
            "frames_accepted": self.accepted,
            "rejected": dict(sorted(refused.items())),
            "rejected_total": sum(refused.values()),
            "dropped": dropped,
            "dropped_total": sum(dropped.values()),
            "frame_rate_hz": round(rate, 2),
            "frame_period_s": round(period, 6),
            "data_age_s": None if age is None else round(age, 4),
            "stale": age is None or age > STALE_PERIODS * period,
            "new_streams": self.new_streams,
            "stream": stream,
            "sources": sources,
        }
