"""Running the engine over a stream of frames: a file after the flight, or a live source.

Live and replay are the same path: the same session code sees every frame; only the clock
differs (paced by source time at ``speed`` times real time, or as fast as possible).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from overplot.aircraft.compiled import compiled
from overplot.channels import PILOT_CONTROLS
from overplot.compare.detectors import Event
from overplot.compare.maneuver import MAX_MANEUVER_S, Maneuver, ManeuverState
from overplot.compare.nonlinear import nonlinear_predictors
from overplot.compare.scoring import metrics_document, score
from overplot.compare.session import ComparisonSession, PairedFrame
from overplot.lti.card import ModelCard
from overplot.lti.statespace import FloatArray
from overplot.record import (
    PREROLL_S,
    Entry,
    EventEntry,
    HaltEntry,
    InitializeEntry,
    ManeuverEntry,
    MetricsEntry,
    NewStreamEntry,
    Recorder,
    SessionEntry,
)
from overplot.record.log import scores_from_dicts
from overplot.telemetry.continuity import Verdict
from overplot.telemetry.frame import Frame
from overplot.telemetry.replay import Clock, paced

RATES = ("q_dps", "p_dps", "r_dps")
QUIET_RATE_DPS = 1.0
QUIET_STICK_IN = 0.1
# at_trim's channels, each with its limit
_QUIET = (*((n, QUIET_RATE_DPS) for n in RATES), *((n, QUIET_STICK_IN) for n in PILOT_CONTROLS))


def make_session(
    cards: Mapping[str, ModelCard],
    *,
    nonlinear: bool = True,
    max_maneuver_s: float = MAX_MANEUVER_S,
) -> ComparisonSession:
    """A session of a test point's linear models, and its nonlinear prediction where the
    aircraft has one (``nonlinear=False`` leaves it out: it costs about a millisecond a frame);
    a maneuver longer than ``max_maneuver_s`` is closed as ``too long``."""
    return ComparisonSession(
        cards,
        predictors=nonlinear_predictors(cards) if nonlinear else (),
        max_maneuver_s=max_maneuver_s,
    )


def wants_initialize(session: ComparisonSession) -> bool:
    """Whether the engineer on console would initialize now, the aircraft being trimmed:
    before the first maneuver, after the data was lost, and again after each maneuver."""
    if session.t_init is None or session.maneuvers.state is ManeuverState.LOST:
        return True
    finished = session.stream_finished  # an older stream's maneuvers are at other times
    last = finished[-1] if finished else None
    return (
        last is not None
        and last.t_end is not None
        and session.t_init < last.t_end
        and session.maneuvers.current is None
    )


def at_trim(values: Mapping[str, float]) -> bool:
    """Whether the aircraft sits at trim in a frame's ``values`` (the live watcher's rule,
    ``at_trim_rows`` the batch path's over a flight): body rates under ``QUIET_RATE_DPS`` and
    the pilot's controls under ``QUIET_STICK_IN`` (a channel the frame lacks is quiet)."""
    return all(abs(values[name]) < limit for name, limit in _QUIET if name in values)


def at_trim_rows(columns: Mapping[str, FloatArray]) -> Any:
    """``at_trim`` of every frame of a flight's ``columns`` (strided, of its frames' matrix),
    in one pass over the frames; True where the flight has none of the channels."""
    judged = [(columns[name], limit) for name, limit in _QUIET if name in columns]
    if not judged:
        return True
    rows = tuple(np.asarray(v, dtype=np.float64) for v, _ in judged)
    return _quiet_rows(rows, np.array([limit for _, limit in judged]))


@compiled
def _quiet_rows(columns: tuple[FloatArray, ...], limits: FloatArray) -> Any:
    """Each frame's ``abs(columns[j]) < limits[j]`` for every j (NaN is not quiet)."""
    n = columns[0].size
    out = np.empty(n, dtype=np.bool_)
    for r in range(n):
        quiet = True
        for j in range(len(columns)):
            if not abs(columns[j][r]) < limits[j]:
                quiet = False
                break
        out[r] = quiet
    return out


class TrimWatcher:
    """Tells when the aircraft is trimmed, as the engineer on console would judge it: body
    rates under ``QUIET_RATE_DPS`` and the pilot's controls centred for ``quiet_s``."""

    def __init__(self, *, quiet_s: float = 1.0) -> None:
        self.quiet_s = quiet_s
        self._since: float | None = None

    def update(self, frame: Frame) -> bool:
        if not at_trim(frame.as_dict()):
            self._since = None
            return False
        if self._since is None or frame.t_s < self._since:  # a new stream's time
            self._since = frame.t_s
        return frame.t_s - self._since >= self.quiet_s


def event_entry(event: Event) -> EventEntry:
    """A detector event as the log and the hard copies keep it."""
    return EventEntry(event.kind, event.channel, event.t_start, event.t_end, event.detail)


@dataclass
class EngineRun:
    """What a run of the engine leaves: the session, its paired frames (all of them when
    kept), and the metrics."""

    session: ComparisonSession
    paired: list[PairedFrame] = field(default_factory=list)
    metrics: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class ManeuverResult:
    """A maneuver as it ended: its paired frames, the events inside it, and its scores, with
    the session it belongs to (its models and channels) and the trim it was flown from (the
    session's may be a newer one already: an initialize ends the maneuver in progress)."""

    session: ComparisonSession
    maneuver: Maneuver
    paired: list[PairedFrame]
    events: list[Event]
    metrics: dict[str, Any]
    trim: dict[str, float]


class Engine:
    """A session with its recorder and subscribers: what ``replay`` and the server drive.

    With ``keep_all`` (a replay) every paired frame is kept for the whole-run metrics; live,
    only the maneuver in progress is (at most its pre-roll and the session's
    ``max_maneuver_s``: a longer one is closed as ``too long``), and each maneuver's frames
    are let go once it has been scored and handed to ``on_maneuver`` (a hard copy), so memory
    stays flat for hours.

    Every ending of a maneuver (quiet, halt, initialize, too long, lost, end of data) reaches
    ``_settle``: it is scored, logged and handed to ``on_maneuver`` the same way.
    """

    def __init__(
        self,
        session: ComparisonSession,
        *,
        recorder: Recorder | None = None,
        on_paired: Callable[[PairedFrame], None] | None = None,
        on_maneuver: Callable[[ManeuverResult], None] | None = None,
        keep_all: bool = True,
    ) -> None:
        self.session = session
        self.recorder = recorder
        self.on_paired = on_paired
        self.on_maneuver = on_maneuver
        self.keep_all = keep_all
        self.run = EngineRun(session)
        self._current: list[PairedFrame] = []  # the maneuver in progress, with its pre-roll
        self._open = 0
        self._recent: deque[PairedFrame] = deque(maxlen=round(PREROLL_S / session.dt_s))
        self._maneuvers_done = 0
        self._events_logged: set[int] = set()
        self.tolerances = {
            c: t for card in session.cards.values() for c, t in card.tolerances.items()
        }
        if recorder is not None:
            recorder.write(
                SessionEntry(
                    testpoint=session.testpoint,
                    dt_s=session.dt_s,
                    channels=tuple(session.channels),
                    sources=tuple(session.sources),
                    cards=dict(session.cards),
                )
            )

    @property
    def retained_frames(self) -> int:
        """The paired frames the engine holds now: the maneuver in progress with its
        pre-roll and the pre-roll ring (and, with ``keep_all``, every one of the run)."""
        kept = len(self.run.paired) if self.keep_all else 0
        return kept + len(self._current) + len(self._recent)

    def initialize(self, t_s: float | None = None, *, window_s: float = 0.5) -> dict[str, float]:
        """Initialize the session; a maneuver it cut short is scored, logged and handed on
        (with the trim it was flown from) before the initialize is logged."""
        flown_from = dict(self.session.trim)
        trim = self.session.initialize(t_s, window_s=window_s)
        assert self.session.t_init is not None  # initialize sets it
        self._settle(trim=flown_from)
        self._log(InitializeEntry(t=self.session.t_init, window_s=window_s, trim=dict(trim)))
        return trim

    def halt(self) -> None:
        maneuver = self.session.halt()
        self._log(HaltEntry(maneuver=maneuver.number if maneuver else None))
        self._settle()

    def feed(self, frame: Frame) -> list[PairedFrame]:
        session = self.session
        paired = session.process(frame)
        if session.verdict is Verdict.NEW_STREAM:
            self._new_stream()
        recorder = self.recorder
        if recorder is not None:
            recorder.frame(frame)
            for p in paired:
                recorder.paired(
                    p,
                    flight=session.flight_channels,
                    predicted=session.channels,
                    sources=session.sources,
                    surfaces=session.rate_surfaces,
                )
        if self.keep_all:
            self.run.paired.extend(paired)
        for p in paired:
            if p.maneuver and p.maneuver != self._open:
                self._open = p.maneuver
                self._current = list(self._recent)  # the pre-roll: the trimmed second before
            if p.maneuver and p.maneuver == self._open:
                self._current.append(p)
            self._recent.append(p)
        if self.on_paired is not None:
            for p in paired:
                self.on_paired(p)
        if paired or self._maneuvers_done < len(session.finished):  # a lost one, too
            self._settle()
        return paired

    def _new_stream(self) -> None:
        """The session ended the old stream: its maneuver and events are logged and handed
        on first, then the new stream's entry."""
        self._settle()
        self._recent.clear()  # the old stream's ticks are no pre-roll of the new one's
        where = self.session.continuity.last_break
        if where is not None:
            self._log(NewStreamEntry(t=where.t_s, previous_t=where.previous_t_s))

    def _log(self, entry: Entry) -> None:
        if self.recorder is not None:
            self.recorder.write(entry)

    def _settle(self, *, trim: Mapping[str, float] | None = None) -> None:
        """Log events that have closed; score and hand on maneuvers that have ended (flown
        from ``trim``: the session's own by default)."""
        for event in self.session.events:
            if event.t_end is not None and id(event) not in self._events_logged:
                self._events_logged.add(id(event))
                self._log(event_entry(event))
        finished = self.session.finished
        while self._maneuvers_done < len(finished):
            maneuver = finished[self._maneuvers_done]
            self._maneuvers_done += 1
            frames = self._current if self._open == maneuver.number else []
            self._current, self._open = [], 0
            result = self._score(maneuver, frames, self.session.trim if trim is None else trim)
            assert maneuver.t_end is not None  # a finished maneuver has ended
            self._log(
                ManeuverEntry(
                    number=maneuver.number,
                    t_start=maneuver.t_start,
                    t_end=maneuver.t_end,
                    halted_by=maneuver.halted_by,
                    metrics=scores_from_dicts(result.metrics),
                )
            )
            if self.on_maneuver is not None:
                self.on_maneuver(result)

    def _score(
        self, maneuver: Maneuver, frames: list[PairedFrame], trim: Mapping[str, float]
    ) -> ManeuverResult:
        session = self.session
        scores = score(
            frames,
            channels=session.channels,
            sources=session.sources,
            tolerances=self.tolerances,
            dt_s=session.dt_s,
        )
        t_end = maneuver.t_end if maneuver.t_end is not None else math.inf
        events = [
            e
            for e in session.events
            if e.t_start <= t_end and (e.t_end is None or e.t_end >= maneuver.t_start)
        ]
        metrics = {s: {c: a.to_dict() for c, a in per.items()} for s, per in scores.items()}
        return ManeuverResult(session, maneuver, frames, events, metrics, dict(trim))

    def finish(self) -> EngineRun:
        session = self.session
        session.close()
        self._settle()
        self.run.metrics = metrics_document(
            testpoint=session.testpoint,
            init_t=session.t_init,
            initializations=session.initializations,
            paired=self.run.paired,
            events=session.events,
            maneuvers=session.finished,
            channels=session.channels,
            sources=session.sources,
            tolerances=self.tolerances,
            dt_s=session.dt_s,
        )
        for event in session.events:
            if id(event) not in self._events_logged:
                self._log(event_entry(event))
        self._log(MetricsEntry(self.run.metrics))
        if self.recorder is not None:
            self.recorder.close()
        return self.run


def replay(
    frames: Iterable[Frame],
    cards: Mapping[str, ModelCard],
    *,
    init_at_s: float | None = None,
    speed: float = 0.0,
    recorder: Recorder | None = None,
    on_paired: Callable[[PairedFrame], None] | None = None,
    on_maneuver: Callable[[ManeuverResult], None] | None = None,
    nonlinear: bool = True,
    clock: Clock | None = None,
    max_maneuver_s: float = MAX_MANEUVER_S,
) -> EngineRun:
    """Run the engine over ``frames``: initialize at ``init_at_s`` (source time), or as the
    engineer on console would (``wants_initialize``: once trimmed, and again after each
    maneuver); ``speed`` 0 is as fast as possible, 1 real time, paced on ``clock`` (default:
    the monotonic clock; ``telemetry.replay.paced``); with ``nonlinear`` the nonlinear
    prediction runs beside the linear one where it exists; a maneuver longer than
    ``max_maneuver_s`` is closed as ``too long``."""
    engine = Engine(
        make_session(cards, nonlinear=nonlinear, max_maneuver_s=max_maneuver_s),
        recorder=recorder,
        on_paired=on_paired,
        on_maneuver=on_maneuver,
    )
    watcher = TrimWatcher()
    for frame in paced(frames, speed=speed, clock=clock):
        engine.feed(frame)
        if not engine.session.verdict.taken:
            continue  # a refused frame tells nothing of the trim either
        trimmed = watcher.update(frame)
        if init_at_s is not None:  # the engineer's call, once
            if engine.session.t_init is None and frame.t_s >= init_at_s - 1e-9:
                engine.initialize(frame.t_s)
        elif trimmed and wants_initialize(engine.session):  # as live: before each maneuver
            engine.initialize(frame.t_s)
    return engine.finish()
