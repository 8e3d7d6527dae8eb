"""The detectors' events against a simulator's truth: each limit the truth records found within
one telemetry sample of its start and end, and no event where the truth has none.

The truth (``sim.run.fly``'s ``truth["limits"]``: ``{surface, kind: rate|position, t_start,
t_end}``) is judged at the simulator's own step; the events (the metrics JSON's ``events``:
``{kind: rate_saturation|position_limit, channel, t_start, t_end}``) at the telemetry's frames,
so one sample (``dt_s``) is the resolution they can be held to.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

EVENT_KIND = {"rate": "rate_saturation", "position": "position_limit"}
"""The truth's kind of limit -> the detector's event kind."""


def _close(event: Mapping[str, Any], truth: Mapping[str, Any], dt_s: float) -> bool:
    slack = dt_s * (1.0 + 1e-6)  # one sample, up to the clocks' round-off
    return (
        event["kind"] == EVENT_KIND[truth["kind"]]
        and event["channel"] == truth["surface"]
        and abs(event["t_start"] - truth["t_start"]) <= slack
        and abs(event["t_end"] - truth["t_end"]) <= slack
    )


def unmatched_limits(
    events: Iterable[Mapping[str, Any]],
    truth_limits: Iterable[Mapping[str, Any]],
    dt_s: float,
    *,
    kind: str = "rate",
) -> tuple[list[Mapping[str, Any]], list[Mapping[str, Any]]]:
    """(the truth's ``kind`` intervals no event matches within one sample, the events of that
    kind that match no truth interval)."""
    truths = [t for t in truth_limits if t["kind"] == kind]
    found = [e for e in events if e["kind"] == EVENT_KIND[kind]]
    missed = [t for t in truths if not any(_close(e, t, dt_s) for e in found)]
    extra = [e for e in found if not any(_close(e, t, dt_s) for t in truths)]
    return missed, extra


def saturation_found_within_one_sample(
    events: Iterable[Mapping[str, Any]], truth_limits: Iterable[Mapping[str, Any]], dt_s: float
) -> bool:
    """Every rate saturation of the truth found, start and end within one sample, and no
    rate-saturation event elsewhere."""
    missed, extra = unmatched_limits(events, truth_limits, dt_s, kind="rate")
    return not missed and not extra
