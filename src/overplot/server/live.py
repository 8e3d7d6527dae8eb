"""The live session: the comparison engine running in the server's event loop, fed by the data
pool, and what it publishes to the viewers (the messages are built in ``messages``, the hard
copies drawn by the ``printer``).

Per frame taken from the pool, in this order, and why:

1. Its source time is judged (``telemetry.continuity``, by the engine's session, or by the
   display's own judge with no test point selected). A refused frame is counted and goes no
   further: the status's rate and data age are of frames taken, never of frames refused.
2. A new stream (the source's time went back: a restarted sender) is logged, counted in the
   status and is a new ``session`` message (not initialized: the page's banner says so).
3. A new set of channels (the first frame, a schema change) is a new ``session`` message:
   the viewers' columns change with it.
4. Auto-initialize watches every frame taken (the aircraft must be seen quiet for a while).
5. Each paired frame the engine completed becomes one ``frame`` message, encoded once, kept
   in the history ring and offered to every viewer. Before initialize (or with no test point
   selected, or after the data was lost) the frame itself is sent: absolute values before
   initialize, measured minus the old trim once lost. The tolerance bands sent are the
   session's own (``PairedFrame.bands``), those it judged by.
6. Events of the current stream that opened or closed become one ``events`` message.
7. Auto-initialize acts last, after the engine has the frame it initializes on.

An exception from one frame is logged and counted; the loop goes on with the next frame.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping
from concurrent.futures import Future
from pathlib import Path
from typing import Any

from overplot.bank.bank import ModelBank
from overplot.channels import STANDARD_CHANNELS, Schema
from overplot.compare import replay
from overplot.compare.maneuver import ManeuverState
from overplot.compare.replay import Engine, ManeuverResult, TrimWatcher, wants_initialize
from overplot.compare.session import PairedFrame
from overplot.pool import DataPool, Subscription
from overplot.record import MarkerEntry, MetaEntry, Recorder
from overplot.report import from_result
from overplot.server import messages
from overplot.server.derived_columns import DerivedColumns
from overplot.server.fanout import Broadcaster
from overplot.server.live_options import SessionFactory
from overplot.server.maneuver_history import ManeuverHistory
from overplot.server.markers import Markers
from overplot.server.messages import RequestError
from overplot.server.naming import hard_copy_path, new_session
from overplot.server.printer import Printed, Printer
from overplot.server.status import engine_status
from overplot.server.telemetry_stats import TelemetryStats
from overplot.server.viewer_feed import ViewerFeed
from overplot.telemetry.continuity import Continuity, StreamBreak, Verdict, current_stream
from overplot.telemetry.frame import Frame

log = logging.getLogger(__name__)

PRIME_S = 2.0  # frames a newly selected test point's session is given from the pool's history


class LiveSession:
    """The engine of the selected test point, fed from ``frames``, publishing to ``viewers``.

    Parameters
    ----------
    bank
        Where the test points' model cards come from.
    frames
        The data pool the telemetry is published to (topic ``topic``).
    viewers
        The fan-out to the connected viewers.
    stats
        The telemetry counters of the status.
    testpoint
        The test point selected at start (None: the operator selects one).
    auto_initialize
        Initialize by itself when the aircraft is seen trimmed (``TrimWatcher``), while not
        initialized or after the data was lost.
    record_dir
        When given, each test point selected is recorded to a folder of its own in it.
    report_dir
        When given, each maneuver's hard copy (PDF) is written there as the maneuver ends, by
        the ``printer`` process, so the display never waits for it.
    make_session
        Makes the comparison session of a test point's cards (by default the linear models
        with the nonlinear prediction where the aircraft has one: ``replay.make_session``).
    on_maneuver
        Called in the event loop with each maneuver as it ends (after its hard copy is
        queued).
    """

    def __init__(
        self,
        *,
        bank: ModelBank,
        frames: DataPool[Frame],
        viewers: Broadcaster,
        stats: TelemetryStats,
        testpoint: str | None = None,
        auto_initialize: bool = False,
        record_dir: Path | None = None,
        report_dir: Path | None = None,
        make_session: SessionFactory = replay.make_session,
        on_maneuver: Callable[[ManeuverResult], None] | None = None,
        topic: str = "flight",
    ) -> None:
        self.bank = bank
        self.pool = frames
        self.viewers = viewers
        self.stats = stats
        self.auto_initialize = auto_initialize
        self.record_dir = record_dir
        self.report_dir = report_dir
        self.topic = topic
        self._make_session = make_session
        self._on_maneuver = on_maneuver
        self._printer = Printer()
        self.engine: Engine | None = None
        self.session_name = ""  # the selected test point's session (``naming``)
        self.feed = ViewerFeed(viewers)
        self.internal_errors = 0
        self._subscription: Subscription[Frame] = frames.subscribe(topic=topic, maxsize=256)
        self._watcher = TrimWatcher()
        self._continuity = Continuity()  # the judge while no test point is selected
        self._schema: Schema | None = None
        self._last: Frame | None = None
        self._channels: tuple[str, ...] = ()
        self._display_trim: dict[str, float] = {}
        self.derived = DerivedColumns(on_change=self._new_epoch)  # computed here for all
        self.markers = Markers(self.feed)
        self.maneuvers = ManeuverHistory(record_dir)
        if testpoint is not None:
            self.select(testpoint)
        else:
            self._new_epoch()

    @property
    def channels(self) -> tuple[str, ...]:
        """The display's columns: the paired channels, then the other standard ones."""
        return self._channels

    @property
    def display_trim(self) -> dict[str, float]:  # what the values sent are measured from
        return self._display_trim

    @property
    def hard_copies(self) -> list[Future[Printed]]:
        """Every maneuver given to the printer, in order (its hard copy's path, its quick look)."""
        return self._printer.jobs

    @property
    def subscription_lost(self) -> int:  # frames lost because the engine fell behind
        return self._subscription.lost

    # -- the loop ------------------------------------------------------------------------
    async def run(self) -> None:
        """Consume the pool until ``close``."""
        async for frame in self._subscription:
            try:
                self.process(frame)
            except Exception:
                self.internal_errors += 1
                log.exception("display: frame at t = %.3f s failed", frame.t_s)

    def process(self, frame: Frame) -> None:
        """One frame from the pool (the order is the module docstring's)."""
        for look in self._printer.quick_looks():  # the maneuvers the printer has finished
            self.feed.quicklook(look)
        engine = self.engine
        if engine is None:  # 1.
            paired: list[PairedFrame] = []
            verdict = self._continuity.judge(frame.t_s)
            where = self._continuity.last_break
            if not verdict.taken:
                self.stats.refused(verdict.value)
        else:
            paired = engine.feed(frame)
            verdict = engine.session.verdict
            where = engine.session.continuity.last_break
        if not verdict.taken:
            return
        self.stats.arrived()
        if verdict is Verdict.NEW_STREAM and where is not None:  # 2.
            self._stream_began(where)
        if frame.schema is not self._schema:  # 3.
            self._schema = frame.schema
            if self._display_channels() != self._channels:
                self._new_epoch()
        trimmed = self._watcher.update(frame)  # 4.
        self._last = frame
        if engine is None:
            self._send_raw(frame)
            return
        for p in paired:  # 5.
            self._send_paired(p, frame)
        session = engine.session
        if session.t_init is None or session.maneuvers.state is ManeuverState.LOST:
            self._send_raw(frame)
        self.feed.events(session.stream_events)  # 6.
        if self.auto_initialize and trimmed and wants_initialize(session):
            log.info("display: the aircraft is trimmed; initializing at t = %.3f s", frame.t_s)
            self.initialize()  # 7.

    def _stream_began(self, where: StreamBreak) -> None:
        log.warning(
            "telemetry: the source time went back from %.3f s to %.3f s: a new stream (a "
            "restarted source?); the trim is void, initialize again",
            where.previous_t_s,
            where.t_s,
        )
        self.stats.new_stream(where)
        self._display_trim = {}
        self._new_epoch()

    def close(self) -> None:
        """Stop consuming, finish the engine (its recorder is closed, a maneuver in progress
        ends) and wait for the hard copies still being written."""
        self._subscription.close()
        if self.engine is not None:
            self.engine.finish()
            self.engine = None
        self._printer.shutdown()

    def _maneuver_ended(self, result: ManeuverResult) -> None:
        """Queue the hard copy of a maneuver that ended (the record is taken now, in the
        loop, so that the session may go on changing while the PDF is drawn)."""
        if result.paired:
            record = from_result(result)
            record.markers = self.markers.within(record.t_start, record.t_end)
            folder = self.report_dir
            path = folder and hard_copy_path(folder, self.session_name, record.number)
            job = self._printer.submit(record, path)  # its quick look goes out once printed
            self.maneuvers.add(self.session_name, record, job)
        if self._on_maneuver is not None:
            self._on_maneuver(result)

    # -- the operator's actions ----------------------------------------------------------
    def select(self, name: str) -> None:
        """Select the test point ``name``: a new session, not initialized.

        Raises
        ------
        RequestError
            404 when the bank has no such test point.
        """
        if name not in self.bank.testpoints:
            raise RequestError(
                f"no test point {name!r}; the bank has {self.bank.testpoints}", status=404
            )
        session = self._make_session(self.bank.cards(name))
        if self.engine is not None:
            self.engine.finish()
        recorder = None
        self.session_name = new_session(name, self.record_dir)
        if self.record_dir is not None:
            recorder = Recorder(
                self.record_dir / self.session_name,
                meta=MetaEntry(source="live", testpoint=name),
            )
        self.engine = Engine(
            session, recorder=recorder, on_maneuver=self._maneuver_ended, keep_all=False
        )
        last = self._last
        if last is not None:  # the recent past of this stream, so that initialize works at once
            recent = self.pool.history(topic=self.topic, last=round(PRIME_S / session.dt_s))
            for old in current_stream(recent):
                if old.t_s <= last.t_s:
                    self.engine.feed(old)
        self.feed.forget_events()
        self.markers.clear()
        self._display_trim = {}
        self._new_epoch()
        log.info("display: test point %s selected", name)

    def initialize(self, *, window_s: float = 0.5) -> dict[str, float]:
        """Capture the trim now (the mean over the last ``window_s``, s) and start the models
        from zero; returns the trim.

        Raises
        ------
        RequestError
            409 when no test point is selected, no flight data has come yet, or none for
            longer than the session's ``lost_after_s`` (the source stopped or is being
            refused: a trim taken from a dead stream's last frames would be a lie).
        """
        engine = self._engine()
        age_s = self.stats.data_age_s()
        if age_s is not None and age_s > engine.session.lost_after_s:
            raise RequestError(
                f"no live flight data: the last frame was taken {age_s:.1f} s ago; "
                "initialize once the telemetry flows",
                status=409,
            )
        try:
            trim = engine.initialize(None, window_s=window_s)
        except RuntimeError as exc:
            raise RequestError(str(exc), status=409) from None
        display_trim = dict(self._last.as_dict()) if self._last is not None else {}
        display_trim.update(trim)
        self._display_trim = display_trim
        self._new_epoch()
        log.info("display: initialized at t = %.3f s", engine.session.t_init or 0.0)
        return trim

    def halt(self) -> int | None:
        """Halt the maneuver in progress; returns its number (None when none was active)."""
        engine = self._engine()
        current = engine.session.maneuvers.current
        engine.halt()
        return None if current is None else current.number

    def marker(self, t_s: float | None, text: str) -> MarkerEntry:
        """An engineer's marker at ``t_s`` (None: now): ``markers.Markers.drop``."""
        now = self._last.t_s if self._last is not None else None
        return self.markers.drop(now if t_s is None else t_s, text, self._engine().recorder)

    def _engine(self) -> Engine:
        if self.engine is None:
            raise RequestError("no test point selected: select one first", status=409)
        return self.engine

    # -- what viewers get ----------------------------------------------------------------
    def _display_channels(self) -> tuple[str, ...]:
        paired = self.engine.session.channels if self.engine is not None else ()
        schema = self._schema.names if self._schema is not None else ()
        extra = [c for c in STANDARD_CHANNELS if c in schema and c not in paired]
        rated = self.engine.session.rate_surfaces if self.engine is not None else ()
        return (*paired, *extra, *self.derived.columns(rated))

    def _new_epoch(self) -> None:
        """New columns or a new meaning of the values: the viewers start their traces again."""
        self._channels = self._display_channels()
        self.feed.new_epoch(self._description)
        self.feed.events(self.engine.session.stream_events if self.engine else [], force=True)

    def history(self) -> bytes:
        """The ``history`` message for a viewer that joins now."""
        return self.feed.history()

    def _send_raw(self, frame: Frame) -> None:
        initialized = bool(self._display_trim)
        row = frame.as_dict()
        shown = self._less_trim(row) if initialized else row
        self._send(frame.t_s, shown | self.derived.row(row, self._display_trim, {}), initialized)

    def _send_paired(self, p: PairedFrame, frame: Frame) -> None:
        """``frame`` completed the tick ``p``: the channels without a prediction show the
        measured values at the tick, as the predicted ones do."""
        computed = self.derived.row(p.measured, self._display_trim, p.rates_dps)
        self._send(frame.t_s, self._less_trim(p.measured) | p.flight | computed, True, p)

    def _less_trim(self, row: Mapping[str, float]) -> dict[str, float]:
        trim = self._display_trim
        return {c: v - trim[c] for c, v in row.items() if c in trim}

    def _send(
        self,
        src_s: float,
        row: Mapping[str, float],
        initialized: bool,
        tick: PairedFrame | None = None,
    ) -> None:
        self.feed.frame(
            messages.frame(
                src_s=src_s, initialized=initialized, channels=self._channels, flight=row, tick=tick
            ),
            paired=tick is not None,
        )

    def description(self) -> dict[str, Any]:
        """The ``session`` message: what is compared, and the channels' columns."""
        return self._description(self.feed.epoch)

    def _description(self, epoch: int) -> dict[str, Any]:
        return messages.session(
            epoch=epoch,
            compared=self.engine.session if self.engine is not None else None,
            channels=self._channels,
            testpoints=self.bank.testpoints,
            dt_s=self.engine.session.dt_s if self.engine else self.stats.nominal_period_s,
            **self.derived.session_fields(self._display_trim),
        )

    def status(self) -> dict[str, Any]:
        """The engine's half of the status: test point, maneuver, engine counters."""
        return engine_status(
            self.engine,
            stats=self.stats,
            subscription_lost=self.subscription_lost,
            internal_errors=self.internal_errors,
        )
