"""The maneuver record: everything a hard copy shows of one maneuver, taken from a maneuver
that has just ended in a live session or from a recording, the same either way."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from overplot.compare.metrics import NOT_EXCITED
from overplot.compare.rates import SlopeEstimator
from overplot.compare.replay import ManeuverResult, event_entry
from overplot.lti.card import ModelCard, SurfaceLimits
from overplot.record import EventEntry, MarkerEntry, Recording, Score
from overplot.record.log import Scores, scores_from_dicts
from overplot.report.quick_look import QuickLook


@dataclass
class ManeuverRecord:
    """Everything a hard copy shows of one maneuver, from a live session or a recording.

    The traces are measured (``flight``) and predicted minus trim, on the time base ``t``
    (the maneuver and its pre-roll); ``rates`` are the surface rates, ``rate_delay_s`` late.
    """

    aircraft: str
    testpoint: str
    number: int
    t_start: float
    t_end: float
    halted_by: str
    t: np.ndarray
    flight: dict[str, np.ndarray]
    predicted: dict[str, dict[str, np.ndarray]]  # source -> channel -> trace
    rates: dict[str, np.ndarray]
    rate_delay_s: float
    events: list[EventEntry]
    metrics: Scores
    trim: dict[str, float]
    cards: dict[str, ModelCard]  # by axis
    tolerances: dict[str, float] = field(default_factory=dict)  # band per channel
    quick_look: QuickLook | None = None  # worked out once, for the hard copy and the page
    markers: list[MarkerEntry] = field(default_factory=list)  # the engineers', in time order

    def __post_init__(self) -> None:
        if not self.tolerances:
            self.tolerances = tolerance_bands(self.metrics)

    @property
    def compared(self) -> list[str]:
        """The measured channels some source predicts, in the flight's order."""
        return [c for c in self.flight if any(c in v for v in self.predicted.values())]

    @property
    def limits(self) -> dict[str, SurfaceLimits]:
        """Every card's surface limits, by surface."""
        limits: dict[str, SurfaceLimits] = {}
        for card in self.cards.values():
            limits |= card.limits
        return limits

    def score(self, source: str, channel: str) -> Score | None:
        return self.metrics.get(source, {}).get(channel)


def verdicts(record: ManeuverRecord) -> list[dict[str, Any]]:
    """Each compared channel's verdict on the primary prediction (the linear one, as the
    metrics JSON's ``channels``), whether it was excited, its U (None where not excited) and
    its noise: what the
    page's quick look shows beside the hard copy's table."""
    source = "linear" if "linear" in record.metrics else next(iter(record.metrics), None)
    rows = []
    for channel in record.compared:
        m = record.score(source, channel) if source is not None else None
        if m is None:
            continue
        judged = m.verdict != NOT_EXCITED and math.isfinite(m.tic)
        rows.append(
            {
                "channel": channel,
                "source": source,
                "verdict": m.verdict or None,
                "excited": m.excited,
                "tic": m.tic if judged else None,
                "noise_rms": m.noise_rms if math.isfinite(m.noise_rms) else None,
            }
        )
    return rows


def tolerance_bands(metrics: Scores) -> dict[str, float]:
    """The tolerance band each channel was scored against (the last finite one)."""
    return {
        channel: m.tolerance
        for per in metrics.values()
        for channel, m in per.items()
        if math.isfinite(m.tolerance)
    }


def from_result(result: ManeuverResult) -> ManeuverRecord:
    """The hard-copy record of a maneuver that has just ended in a live session."""
    session = result.session
    frames = result.paired
    m = result.maneuver
    return ManeuverRecord(
        aircraft=next(iter(session.cards.values())).provenance.get("aircraft", "?"),
        testpoint=session.testpoint,
        number=m.number,
        t_start=m.t_start,
        t_end=m.t_end if m.t_end is not None else (frames[-1].t_s if frames else m.t_start),
        halted_by=m.halted_by,
        t=np.array([p.t_s for p in frames]),
        flight={
            c: np.array([p.flight.get(c, np.nan) for p in frames]) for c in session.flight_channels
        },
        predicted={
            s: {
                c: np.array([p.predicted.get(s, {}).get(c, np.nan) for p in frames])
                for c in session.channels
            }
            for s in session.sources
        },
        rates={
            s: np.array([p.rates_dps.get(s, np.nan) for p in frames]) for s in session.rate_surfaces
        },
        rate_delay_s=session.rate_delay_s,
        events=[event_entry(e) for e in result.events],
        metrics=scores_from_dicts(result.metrics),
        trim=dict(result.trim),
        cards=dict(session.cards),
    )


def _group(
    paired: Mapping[str, np.ndarray], prefix: str, keep: np.ndarray
) -> dict[str, np.ndarray]:
    return {k.removeprefix(prefix): v[keep] for k, v in paired.items() if k.startswith(prefix)}


def from_recording(recording: Recording, number: int) -> ManeuverRecord:
    """The hard-copy record of maneuver ``number`` of a recording (a KeyError naming the
    maneuvers there are when it has no such maneuver, a ``RecordingError`` saying what is
    missing when the recording was cut short before its end)."""
    entry = recording.whole_maneuver(number)
    session = recording.session
    paired = recording.paired
    # The maneuver's frames and its pre-roll, as the live hard copy has them.
    keep = entry.span(paired["t"])
    channels = session.channels if session else ()
    sources = session.sources if session else ()
    trim = recording.trim_before(entry)
    return ManeuverRecord(
        aircraft=session.aircraft if session else "?",
        testpoint=session.testpoint if session else "?",
        number=number,
        t_start=entry.t_start,
        t_end=entry.t_end,
        halted_by=entry.halted_by,
        t=paired["t"][keep],
        flight=_group(paired, "flight.", keep),
        predicted={
            s: {c: paired[f"{s}.{c}"][keep] for c in channels if f"{s}.{c}" in paired}
            for s in sources
        },
        rates=_group(paired, "rate.", keep),
        rate_delay_s=SlopeEstimator(dt_s=session.dt_s).delay_s if session else 0.0,
        events=recording.events_in(entry),
        metrics=entry.metrics,
        trim=dict(trim or {}),
        cards=dict(session.cards) if session else {},
        markers=recording.markers_in(entry),
    )
