"""``overplot serve --bus URL --stream NAME``: a display server with no engine, fed by the
bus (docs/bus.md). ``BusFollower`` is its host (``display.FeedHost``) and its remote engine
(``display.Remote``):

- at start (and when its stream appears) it takes the latest ``session``, ``events`` and
  ``status`` messages, then follows the stream from ``viewer_feed.HISTORY_S`` ago, so a
  late page starts from a full window; messages of an epoch before the latest session, and
  those already taken, are skipped by their stream sequence. When the connection comes back
  it follows the stream again from the sequence after the last it took (``_follow``): the
  client's ordered consumer does not outlive a restarted nats-server (its consumer is gone,
  and no heartbeat comes to say so).
- a display answers its viewers only once that backfill is taken (``backfill``: the server
  opens its port after it, ``bus_streams`` lists a stream found later after it): a viewer
  let in before would be given a partial history and the rest as live frames, of which its
  queue keeps the last few (``fanout``): a blank chart.
- every message goes to its own ``ViewerFeed`` as the engine encoded it (``receive``).
- the operator's actions are NATS requests to the engine with the token the page gave; the
  engine's answer, or its refusal, is the page's.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import logging
import time
from collections.abc import Callable
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import Any

from nats.aio.msg import Msg
from nats.errors import Error as NatsError
from nats.errors import NoRespondersError
from nats.errors import TimeoutError as NatsTimeout
from nats.js.api import ConsumerConfig, DeliverPolicy
from nats.js.client import JetStreamContext
from nats.js.errors import NotFoundError
from starlette.applications import Starlette

from overplot.bus.link import BusDeniedError, BusLink
from overplot.bus.subjects import (
    control_subject,
    every_kind,
    kind_of,
    query_subject,
    report_bucket,
    stream_name,
    subject,
)
from overplot.pool import DataPool
from overplot.server import messages
from overplot.server.app import build_app
from overplot.server.bus_maneuvers import (
    MANEUVER,
    fetch_report,
    fetch_view,
    list_bucket,
    listing_of,
)
from overplot.server.display import Display
from overplot.server.fanout import Broadcaster
from overplot.server.messages import RequestError
from overplot.server.run import DisplayServer
from overplot.server.status import engine_status
from overplot.server.telemetry_stats import STALE_PERIODS, TelemetryStats
from overplot.server.viewer_feed import HISTORY_S, ViewerFeed

log = logging.getLogger(__name__)

REQUEST_TIMEOUT_S = 5.0
RETRY_S = 1.0  # while the engine has not made its stream yet
BACKFILL_S = 15.0  # at most, the wait for the stream's history at start (60 s: ~10k messages)
CAUGHT_UP_S = 0.1  # how often the backfill looks whether the consumer has delivered it all
STATUS_INTERVAL_S = 0.25  # how often a display pushes the status to its viewers
# taken first: the stream may hold them from long ago
LATEST = ("session", "events", "markers", "maneuvers", "status")


class BusFollower:
    """The display's feed from stream ``stream`` on the bus of ``link``."""

    def __init__(self, link: BusLink, stream: str, viewers: Broadcaster) -> None:
        self.link = link
        self.stream = stream
        self.feed = ViewerFeed(viewers)
        self.messages = 0
        self.missed = 0  # stream sequences never delivered (aged out, or lost)
        self._last_seq = 0
        self._floors: dict[str, int] = {}  # per kind: sequences up to it are taken or stale
        self._engine: dict[str, Any] | None = None
        self._newest_frame_at: float | None = None  # the bus's timestamp, Unix s
        self._subscription: JetStreamContext.PushSubscription | None = None
        self._engine_at: float | None = None  # the bus's timestamp of its newest status, Unix s
        self._maneuvers: list[dict[str, Any]] = []  # the engine's history, as it last published

    async def run(self) -> None:
        self.link.on_back.append(self._resume)
        if self._subscription is None:  # not followed yet by ``backfill``
            await self._follow()
        await asyncio.Event().wait()  # until cancelled, as the app stops

    async def backfill(self, timeout_s: float = BACKFILL_S) -> bool:
        """Follow the stream and wait until the consumer has delivered what it held (the
        last ``HISTORY_S``) and every message of it is taken; False when the stream is not
        there yet (nothing to fill: ``run`` follows it when it comes) or it took longer than
        ``timeout_s``. Done before the display lets a viewer in."""
        js = self.link.client.jetstream()
        try:
            await js.stream_info(stream_name(self.stream))
        except (NatsError, TimeoutError):
            return False
        await self._follow()
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            sub = self._subscription
            with contextlib.suppress(NatsError, TimeoutError):
                # none left at the server, none in the client's buffer
                if (
                    sub is not None
                    and (await sub.consumer_info()).num_pending == 0
                    and (sub.pending_msgs == 0)
                ):
                    return True
            await asyncio.sleep(CAUGHT_UP_S)
        log.warning("bus %s: the history of %s not taken within %g s", self.link.url,
                    self.stream, timeout_s)  # fmt: skip
        return False

    async def _follow(self) -> None:
        """Subscribe to the stream: at first from the latest messages and ``HISTORY_S`` ago,
        later from the sequence after the last taken; retried while the stream is not there
        (the engine has not made it yet) or the bus does not answer."""
        js = self.link.client.jetstream()
        while True:
            try:
                if self._last_seq:
                    config = ConsumerConfig(
                        deliver_policy=DeliverPolicy.BY_START_SEQUENCE,
                        opt_start_seq=self._last_seq + 1,
                    )
                else:
                    await self._take_latest()
                    start = datetime.now(UTC) - timedelta(seconds=HISTORY_S)
                    config = ConsumerConfig(
                        deliver_policy=DeliverPolicy.BY_START_TIME, opt_start_time=start
                    )
                self._subscription = await js.subscribe(
                    every_kind(self.stream), stream=stream_name(self.stream), cb=self._on,
                    ordered_consumer=True, config=config,
                )  # fmt: skip
                return
            except NatsError as exc:
                log.debug("bus %s: following %s: %s", self.link.url, self.stream, exc)
                await asyncio.sleep(RETRY_S)

    async def _resume(self) -> None:
        """The connection is back: follow the stream again where it was left."""
        old, self._subscription = self._subscription, None
        if old is None:
            return  # ``_follow`` is still trying
        with contextlib.suppress(NatsError):
            await old.unsubscribe()
        await self._follow()

    async def _take_latest(self) -> None:
        js = self.link.client.jetstream()
        for kind in LATEST:
            try:
                raw = await js.get_last_msg(stream_name(self.stream), subject(self.stream, kind))
            except NotFoundError as exc:
                if "stream" in str(exc.description or "").lower():
                    raise  # no stream yet
                continue
            if raw.seq is None or raw.data is None:
                continue
            self._floors[kind] = raw.seq
            if kind == "status" and raw.time is not None:
                self._engine_at = raw.time.timestamp()
            self._take(kind, raw.data)
        self._floors["*"] = self._floors.get("session", 0)

    async def _on(self, msg: Msg) -> None:
        meta = msg.metadata
        seq = meta.sequence.stream
        if seq <= self._last_seq:
            return  # taken already (a consumer of before ``_resume`` still delivering)
        self.messages += 1
        if self._last_seq and seq > self._last_seq + 1:
            self.missed += seq - self._last_seq - 1
        self._last_seq = max(self._last_seq, seq)
        kind = kind_of(msg.subject)
        if seq <= self._floors.get(kind, self._floors.get("*", 0)):
            return
        if kind in ("frames", "paired"):
            self._newest_frame_at = meta.timestamp.timestamp()
        elif kind == "status":
            self._engine_at = meta.timestamp.timestamp()
        self._take(kind, msg.data)

    def _take(self, kind: str, data: bytes) -> None:
        if kind == "status":
            self._engine = json.loads(data)
        elif kind == "maneuvers":
            self._maneuvers = listing_of(data, self.stream)
        else:
            self.feed.receive(kind, data)

    def close(self) -> None:
        """Nothing to finish here: the engine is elsewhere."""

    # -- display.FeedHost ------------------------------------------------------------------
    def status(self) -> dict[str, Any]:
        """The engine's half of the status as it last published it, and the bus's."""
        now = time.time()
        silent_s = None if self._engine_at is None else now - self._engine_at
        if self._engine is not None:
            out = dict(self._engine)
            if silent_s is not None:
                out["telemetry"] = aged(out["telemetry"], silent_s)
        else:
            out = engine_status(
                None, stats=TelemetryStats(), subscription_lost=0, internal_errors=0
            )
        lag_s = None if self._newest_frame_at is None else now - self._newest_frame_at
        out["bus"] = {
            "url": self.link.url,
            "stream": self.stream,
            "connected": self.link.connected,
            "lag_s": lag_s,
            "missed": self.missed,
            "messages": self.messages,
            "losses": self.link.losses,
            "down_s": self.link.down_s(),
            "last_gap_s": self.link.last_gap_s,
            "last_gap_end": self.link.last_gap_end,
            "engine": out.get("bus"),
            "engine_age_s": silent_s,
        }
        return out

    def history(self) -> bytes:
        return self.feed.history()

    def description(self) -> dict[str, Any]:
        if self.feed.session_message is None:
            return messages.session(
                epoch=0, compared=None, channels=(), testpoints=[], dt_s=0.0, trim={}
            )
        session: dict[str, Any] = json.loads(self.feed.session_message)
        return session

    # -- display.Remote ------------------------------------------------------------------
    async def request(
        self, action: str, parsed: dict[str, Any], token: str | None
    ) -> dict[str, Any]:
        """``action`` done by the engine, or refused there (``RequestError``, its status)."""
        data = messages.encode({"token": token, "body": parsed})
        try:
            reply = await self.link.request(
                control_subject(self.stream, action), data, timeout_s=REQUEST_TIMEOUT_S
            )
        except BusDeniedError:  # a viewers-only display's bus user (docs/bus.md)
            raise RequestError(
                "this display server may not send control requests (its bus user is a viewer's)",
                status=403,
            ) from None
        except NoRespondersError:
            raise RequestError(f"no engine answers on stream {self.stream}", status=503) from None
        except NatsTimeout:
            raise RequestError(f"the engine of {self.stream} did not answer", status=504) from None
        answer = json.loads(reply.data)
        if answer.get("status") != 200:
            raise RequestError(str(answer.get("error")), status=int(answer.get("status", 502)))
        body: dict[str, Any] = answer["body"]
        return body

    # -- bus_maneuvers.RemoteHistory ---------------------------------------------------------
    def maneuver_listing(self) -> list[dict[str, Any]]:
        return self._maneuvers

    async def maneuver_frames(self, session: str, number: int) -> bytes:
        """The engine's view of its recorded maneuver, in as many parts as it says
        (``RequestError`` as it refuses)."""

        async def ask(data: bytes) -> Msg:
            try:
                return await self.link.request(
                    query_subject(self.stream, MANEUVER), data, timeout_s=REQUEST_TIMEOUT_S
                )
            except NoRespondersError:
                raise RequestError(
                    f"no engine answers on stream {self.stream}", status=503
                ) from None
            except NatsTimeout:
                raise RequestError(
                    f"the engine of {self.stream} did not answer", status=504
                ) from None

        return await fetch_view(ask, session, number)

    # -- bus_maneuvers.RemoteReports ---------------------------------------------------------
    def printing(self) -> bool:
        """Whether the engine prints hard copies (its status says; till then, yes)."""
        return bool(((self._engine or {}).get("bus") or {}).get("printing", True))

    async def report_listing(self) -> list[dict[str, Any]]:
        js = self.link.client.jetstream()
        return await list_bucket(js, report_bucket(self.stream), self.stream)

    async def report(self, name: str) -> bytes:
        return await fetch_report(self.link.client.jetstream(), report_bucket(self.stream), name)


def aged(telemetry: dict[str, Any], silent_s: float) -> dict[str, Any]:
    """The engine's telemetry status ``silent_s`` after it was published: its data is that
    much older, and stale once older than the rule (``telemetry_stats.STALE_PERIODS``) says,
    so a display whose engine is gone does not show the last fresh age for ever."""
    age = telemetry.get("data_age_s")
    if age is None:
        return telemetry
    age += silent_s
    stale = bool(telemetry.get("stale")) or age > STALE_PERIODS * telemetry["frame_period_s"]
    return telemetry | {"data_age_s": round(age, 4), "stale": stale}


def follower_display(link: BusLink, stream: str, report_dir: Path) -> Display:
    """The display of ``stream`` on ``link``'s bus: its own follower, feed and viewers."""
    viewers = Broadcaster()
    follower = BusFollower(link, stream, viewers)
    return Display(
        bank=None, pool=DataPool(), host=follower, live=None, remote=follower,
        viewers=viewers, stats=TelemetryStats(), report_dir=report_dir,
        operator_token="", status_interval_s=STATUS_INTERVAL_S,
    )  # fmt: skip


def follower_of(display: Display) -> BusFollower:
    """The follower of a display ``follower_display`` made."""
    assert isinstance(display.host, BusFollower)
    return display.host


def serve_bus(
    *,
    url: str,
    stream: str,
    host: str = "127.0.0.1",
    port: int = 8040,
    report_dir: Path = Path("out/reports"),
    announce: Callable[[str], None] = print,
) -> None:
    """Serve a display fed by ``stream`` on the bus at ``url`` until Ctrl-C.

    Raises
    ------
    BusError
        When the bus does not answer at start.
    OSError
        When the port is taken.
    """

    async def main() -> None:
        link = BusLink(url, name=f"overplot-display-{stream}", announce=announce)
        await link.connect()
        display = follower_display(link, stream, report_dir)
        await follower_of(display).backfill()  # before the port opens: no viewer before it
        shown = f"bus: stream {stream} on {url}; the operator's token goes to its engine"
        await serve_until_stopped(link, build_app(display), host, port, announce, shown)

    asyncio.run(main())


async def serve_until_stopped(
    link: BusLink, app: Starlette, host: str, port: int, announce: Callable[[str], None],
    shown: str,
) -> None:  # fmt: skip
    """``app`` served on ``host:port`` until Ctrl-C (its address, then ``shown``, announced),
    then the bus's ``link`` closed: the end of every ``serve --bus``."""
    server = DisplayServer(app, host=host, port=port, announce=announce)
    try:
        await server.start()
        announce(f"overplot display: {server.url} (watch)")
        announce(shown)
        await server.wait()
    finally:
        await link.close()
