"""The entries of a recording's log, typed, and their one JSON form.

``log.jsonl`` holds one JSON object a line, its ``type`` naming the entry:

- ``meta`` — the recording's format and version, its source and test point (first line);
- ``session`` — a session's test point, frame interval, channels, sources and model cards;
- ``action`` — an operator action: ``initialize`` (time, window, the trim captured) or
  ``halt`` (the maneuver it ended, if any); or an engineer's ``marker`` (a time and a short
  text);
- ``event`` — a detector event (kind, channel, start, end, detail);
- ``new_stream`` — the source's time went back (a restarted sender, the next recording):
  the old stream's last source time and the new one's first; the trim before it is void;
- ``maneuver`` — a maneuver as it ended: number, start, end, what ended it, and its
  agreement scores per source and channel;
- ``metrics`` — the whole run's ``--metrics-json`` document, last.

``entry_json`` writes an entry, ``parse_entry`` reads one back; nothing else knows the form.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import MISSING, asdict, dataclass, field, fields
from types import MappingProxyType
from typing import Any, TypeAlias, TypeVar

import numpy as np
import numpy.typing as npt

from overplot.lti.card import ModelCard

FORMAT = "overplot-recording"
VERSION = 1
# A maneuver's record starts this long before its first input: the trimmed second the hard
# copy shows and identification fits from (the engine keeps as many frames before it).
PREROLL_S = 1.0


@dataclass(frozen=True)
class MetaEntry:
    """What the recording is: its format, and the source and test point it was made of."""

    source: str = ""
    testpoint: str = ""
    format: str = FORMAT
    version: int = VERSION


@dataclass(frozen=True)
class SessionEntry:
    """A comparison session as it started: what it predicts, from which model cards."""

    testpoint: str
    dt_s: float
    channels: tuple[str, ...]
    sources: tuple[str, ...]
    cards: Mapping[str, ModelCard]  # by axis

    @property
    def aircraft(self) -> str:
        card = next(iter(self.cards.values()), None)
        return "?" if card is None else card.provenance.get("aircraft", "?")


@dataclass(frozen=True)
class InitializeEntry:
    """The operator's initialize at source time ``t``: the trim captured over ``window_s``."""

    t: float
    window_s: float
    trim: Mapping[str, float]


@dataclass(frozen=True)
class HaltEntry:
    """The operator's halt, and the maneuver it ended (None when none was running)."""

    maneuver: int | None


MAX_MARKER_CHARS = 80


@dataclass(frozen=True)
class MarkerEntry:
    """An engineer's marker: a moment of source time ``t`` named by a short ``text``."""

    t: float
    text: str

    def within(self, t_start: float, t_end: float) -> bool:
        return t_start - PREROLL_S - 1e-9 <= self.t <= t_end + 1e-9

    def to_dict(self) -> dict[str, Any]:
        """The marker as the page, the metrics and ``identify``'s JSON give it."""
        return {"t_s": self.t, "text": self.text}


@dataclass(frozen=True)
class NewStreamEntry:
    """A new stream began at source time ``t``: the source's time went back from
    ``previous_t`` (``telemetry.continuity``). The session waits for a new initialize."""

    t: float
    previous_t: float


@dataclass(frozen=True)
class EventEntry:
    """A detector event; ``t_end`` None when it was still open as the recording ended."""

    kind: str
    channel: str
    t_start: float
    t_end: float | None
    detail: str = ""

    def overlaps(self, t_start: float, t_end: float) -> bool:
        return self.t_start <= t_end and (self.t_end or math.inf) >= t_start


@dataclass(frozen=True)
class Score:
    """One prediction's agreement on one channel over a maneuver (``compare.metrics.
    Agreement`` as the log keeps it)."""

    tic: float
    bias_proportion: float
    variance_proportion: float
    covariance_proportion: float
    rms: float
    max_abs: float
    tolerance: float
    longest_outside_s: float
    within_tolerance: bool | None  # None: the channel was not excited
    lag_s: float
    frames: int
    # the verdict against the noise (recordings from before it have none: NaN, "")
    noise_rms: float = math.nan
    excited: bool = True
    verdict: str = ""
    spikes_excluded: int = 0

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Score:
        return _build(cls, data, "score")


Scores: TypeAlias = Mapping[str, Mapping[str, Score]]  # {source: {channel: Score}}


@dataclass(frozen=True)
class ManeuverEntry:
    """A maneuver as it ended, with its scores."""

    number: int
    t_start: float
    t_end: float
    halted_by: str
    metrics: Scores = field(default_factory=dict)

    def span(self, t: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
        """Which of the times ``t`` are in the maneuver or its pre-roll."""
        return (t >= self.t_start - PREROLL_S - 1e-9) & (t <= self.t_end + 1e-9)


@dataclass(frozen=True)
class MetricsEntry:
    """The whole run's metrics document (``--metrics-json``, a contract of DESIGN.md)."""

    document: Mapping[str, Any]


Entry: TypeAlias = (
    MetaEntry
    | SessionEntry
    | InitializeEntry
    | HaltEntry
    | MarkerEntry
    | NewStreamEntry
    | EventEntry
    | ManeuverEntry
    | MetricsEntry
)


def scores_from_dicts(metrics: Mapping[str, Mapping[str, Mapping[str, Any]]]) -> Scores:
    """``{source: {channel: Agreement.to_dict()}}`` as typed scores."""
    return {s: {c: Score.from_dict(m) for c, m in per.items()} for s, per in metrics.items()}


# -- the JSON form --------------------------------------------------------------------------
def entry_json(entry: Entry) -> dict[str, Any]:
    """The entry as its log line's object, ``type`` first."""
    match entry:
        case MetaEntry():
            return {"type": "meta", **asdict(entry)}
        case SessionEntry():
            return {
                "type": "session",
                "testpoint": entry.testpoint,
                "dt_s": entry.dt_s,
                "channels": list(entry.channels),
                "sources": list(entry.sources),
                "cards": {axis: card.to_dict() for axis, card in entry.cards.items()},
            }
        case InitializeEntry():
            return {"type": "action", "action": "initialize", **asdict(entry)}
        case HaltEntry():
            return {"type": "action", "action": "halt", "maneuver": entry.maneuver}
        case MarkerEntry():
            return {"type": "action", "action": "marker", **asdict(entry)}
        case NewStreamEntry():
            return {"type": "new_stream", **asdict(entry)}
        case EventEntry():
            return {"type": "event", **asdict(entry)}
        case ManeuverEntry():
            return {
                "type": "maneuver",
                **{f.name: getattr(entry, f.name) for f in fields(entry) if f.name != "metrics"},
                "metrics": {
                    s: {c: asdict(m) for c, m in per.items()} for s, per in entry.metrics.items()
                },
            }
        case MetricsEntry():
            return {"type": "metrics", **entry.document}


def parse_entry(data: object) -> Entry:
    """One log line's object as its entry.

    Raises
    ------
    ValueError
        When it is not an object, names no known ``type`` or lacks a field (the message says
        which); the reader adds the file and line.
    """
    if not isinstance(data, dict):
        raise ValueError(f"expected a JSON object, got {type(data).__name__}")
    kind = data.get("type")
    body = {k: v for k, v in data.items() if k != "type"}
    if kind == "meta":
        known = {f.name for f in fields(MetaEntry)}
        return _build(MetaEntry, {k: v for k, v in body.items() if k in known}, "meta")
    if kind == "session":
        cards = body.get("cards")
        if not isinstance(cards, dict):
            raise ValueError("session: field 'cards': expected an object of model cards")
        body["cards"] = MappingProxyType({a: ModelCard.from_dict(c) for a, c in cards.items()})
        for name in ("channels", "sources"):
            body[name] = tuple(_field(body, name, list, "session"))
        return _build(SessionEntry, body, "session")
    if kind == "action":
        action = body.pop("action", None)
        if action == "initialize":
            return _build(InitializeEntry, body, "initialize")
        if action == "halt":
            return _build(HaltEntry, body, "halt")
        if action == "marker":
            return _build(MarkerEntry, body, "marker")
        raise ValueError(f"action: expected 'initialize', 'halt' or 'marker', got {action!r}")
    if kind == "new_stream":
        return _build(NewStreamEntry, body, "new_stream")
    if kind == "event":
        return _build(EventEntry, body, "event")
    if kind == "maneuver":
        body["metrics"] = scores_from_dicts(_field(body, "metrics", dict, "maneuver"))
        return _build(ManeuverEntry, body, "maneuver")
    if kind == "metrics":
        return MetricsEntry(body)
    raise ValueError(f"unknown entry type {kind!r}")


_TYPES: dict[str, tuple[type, ...]] = {
    "str": (str,),
    "int": (int,),
    "float": (int, float),
    "bool": (bool,),
    "bool | None": (bool, type(None)),
    "float | None": (int, float, type(None)),
    "int | None": (int, type(None)),
}


def _field(body: Mapping[str, Any], name: str, kind: type, what: str) -> Any:
    value = body.get(name)
    if not isinstance(value, kind):
        raise ValueError(f"{what}: field {name!r}: expected {kind.__name__}, got {value!r}")
    return value


T = TypeVar("T")


def _build(cls: type[T], body: Mapping[str, Any], what: str) -> T:
    """``cls(**body)``, every scalar field checked against its annotation."""
    names = {f.name for f in fields(cls)}  # type: ignore[arg-type]  # a dataclass
    if extra := set(body) - names:
        raise ValueError(f"{what}: unknown fields {sorted(extra)}")
    for f in fields(cls):  # type: ignore[arg-type]
        if f.name not in body:
            if f.default is MISSING and f.default_factory is MISSING:
                raise ValueError(f"{what}: field {f.name!r} is missing")
            continue
        allowed = _TYPES.get(str(f.type))
        value = body[f.name]
        if allowed is not None and (
            not isinstance(value, allowed) or (bool not in allowed and isinstance(value, bool))
        ):
            raise ValueError(f"{what}: field {f.name!r}: expected {f.type}, got {value!r}")
    return cls(**body)
