"""``overplot engine``: the live session of ``serve`` (receivers, pool, engine, recorder,
printer) with no web display, publishing its viewer messages to the bus as they were
encoded, and answering the operator's control requests (docs/bus.md).

- ``BusPublisher`` is the feed's sink (``viewer_feed.FeedSink``): each message onto its
  subject (``bus.subjects``) in order, from one task, so the engine never waits for the bus.
  While the bus is down the messages are held (at most ``--history-s`` of them, the oldest
  dropped first and counted, ``failed``) and published in order when it is back, after the
  last second before it went again (``RESEND_S``: JetStream drops those it holds by their
  ids), so the displays following fill the gap from the stream. The engine and its
  recording never wait for it.
- ``answer`` is a control request's answer: the token is checked by the HTTP API's rule
  (``display.is_operator``), the body by the same checks, the action done by ``control``.
- A restarted engine numbers its epochs on from the last its stream holds
  (``last_epoch``): its first session is a new epoch to the displays following the stream,
  even where it is the same bytes as the old engine's first.
- The session and events messages are published again every ``REFRESH_S`` (the stream keeps
  only ``--history-s``), the engine's status every ``STATUS_INTERVAL_S``.
- Every telemetry frame the engine takes from its pool goes on ``raw`` as the overplot
  datagram, encoded once, with the schema announced by the datagram's rule
  (``publish_raw``; ``bus.replay`` reads them back for ``replay --bus``).
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import logging
import secrets
import signal
import time
from collections import deque
from collections.abc import Callable
from pathlib import Path
from typing import Any, Unpack

from nats.aio.client import Client
from nats.aio.msg import Msg
from nats.errors import Error as NatsError
from nats.js.api import StorageType
from nats.js.errors import BadRequestError, NotFoundError

from overplot.bank.bank import ModelBank
from overplot.bus.link import BusLink
from overplot.bus.subjects import (
    HISTORY_S,
    control_subject,
    query_subject,
    report_bucket,
    stream_name,
    subject,
    subjects,
)
from overplot.pool import DataPool, Subscription
from overplot.server import incoming, messages
from overplot.server.bus_maneuvers import (
    MANEUVER,
    ManeuverAnswers,
    publish_maneuvers,
    put_hard_copies,
)
from overplot.server.control import ACTIONS, TITLES, allowed, perform, refusal, refused
from overplot.server.display import is_engineer, is_operator
from overplot.server.fanout import Broadcaster
from overplot.server.live import LiveSession
from overplot.server.live_options import LiveOptions
from overplot.server.messages import RequestError
from overplot.server.telemetry_feed import TelemetryFeed
from overplot.server.telemetry_stats import TelemetryStats
from overplot.server.tokens import ENGINEER_TOKEN_ENV, resolve_operator_token
from overplot.telemetry.datagram_sender import AnnouncingEncoder
from overplot.telemetry.frame import Frame
from overplot.telemetry.sources import TelemetryIn

log = logging.getLogger(__name__)

STATUS_INTERVAL_S = 0.25
MAX_QUEUED = 4096  # raw frames waiting for their datagram encoder (100 s at 40 Hz)
HELD_PER_S = 400.0  # messages held for the bus at most, a second of --history-s (~85 usually)
RESEND_S = 1.0  # sent again when the bus is back: what it may have lost in flight
WAIT_BACK_S = 0.1  # while the bus is down: how often the publisher looks again
DRAIN_S = 2.0  # at the end: how long the publisher may take to publish what it holds
MSG_ID = "Nats-Msg-Id"  # JetStream's header: a message published twice is stored once


class BusPublisher:
    """The feed's messages onto the bus of ``link``, in order (see the module's docstring)."""

    def __init__(self, link: BusLink, stream: str, history_s: float = HISTORY_S) -> None:
        self.link = link
        self.stream = stream
        self.history_s = history_s
        self.max_held = max(1, round(history_s * HELD_PER_S))
        self.published = 0
        self.failed = 0  # never published: held longer than ``history_s``, or over ``max_held``
        self.delayed = 0  # published late: held while the bus was down
        self._run = secrets.token_hex(6)  # the messages' ids: ``<run>-<n>``, unique per run
        self._sent = 0
        self._late = 0  # of the messages held, those held while the bus was down
        self._recent: deque[tuple[float, str, bytes, str]] = deque()  # sent in the last RESEND_S
        # (enqueued at, monotonic s; subject; data; id), oldest first
        self._queue: deque[tuple[float, str, bytes, str]] = deque()
        self._wake = asyncio.Event()

    @property
    def held(self) -> int:
        """Messages waiting to be published (while the bus is down: the ones it will get)."""
        return len(self._queue)

    def publish(self, kind: str, data: bytes) -> None:
        if len(self._queue) >= self.max_held:
            self._queue.popleft()
            self.failed += 1
        self._sent += 1
        self._queue.append(
            (time.monotonic(), subject(self.stream, kind), data, f"{self._run}-{self._sent}")
        )
        self._wake.set()

    async def run(self) -> None:
        """Publish the messages held, oldest first; while the bus is down, hold on (dropping
        what is older than ``history_s``) and go on when it is back. Then the last
        ``RESEND_S`` published before it was lost go again first, under the same ids: those
        the bus had not stored when it went (written, never taken) are stored now, those it
        had are dropped by JetStream (its duplicate window), so the stream misses none and
        holds none twice, in order."""
        client = self.link.client
        losses = self.link.losses
        while True:
            while self._queue:
                self._drop_aged()
                if not self._queue:
                    break
                if not self.link.connected:
                    await asyncio.sleep(WAIT_BACK_S)
                    continue
                if self.link.losses != losses:  # lost and back since the last publish
                    losses = self.link.losses
                    self._late = len(self._queue)
                    await self._send(client, list(self._recent))
                at, name, data, msg_id = self._queue[0]
                if not await self._send(client, [(at, name, data, msg_id)]):
                    await asyncio.sleep(WAIT_BACK_S)
                    continue
                self._queue.popleft()
                self.published += 1
                self._recent.append((time.monotonic(), name, data, msg_id))  # when sent
                while self._recent and self._recent[0][0] < time.monotonic() - RESEND_S:
                    self._recent.popleft()
                if self._late:
                    self._late -= 1
                    self.delayed += 1
            self._wake.clear()
            await self._wake.wait()

    async def _send(self, client: Client, held: list[tuple[float, str, bytes, str]]) -> bool:
        """Publish ``held``; False if the bus went before all of them were written."""
        try:
            for _, name, data, msg_id in held:
                await client.publish(name, data, headers={MSG_ID: msg_id})
        except NatsError:
            return False
        return True

    def _drop_aged(self) -> None:
        """Drop (and count) the oldest messages held longer than the stream would keep them."""
        oldest = time.monotonic() - self.history_s
        while self._queue and self._queue[0][0] < oldest:
            self._queue.popleft()
            self.failed += 1

    async def drain(self, timeout_s: float) -> None:
        """Wait until nothing is held, the bus being up, for ``timeout_s`` at most."""
        deadline = time.monotonic() + timeout_s
        while self._queue and self.link.connected and time.monotonic() < deadline:
            await asyncio.sleep(WAIT_BACK_S / 2)

    def close(self) -> None:
        """What is still held is not published: counted with the failed."""
        self.failed += len(self._queue)
        self._queue.clear()

    def status(self) -> dict[str, Any]:
        return {
            "url": self.link.url,
            "stream": self.stream,
            "connected": self.link.connected,
            "published": self.published,
            "failed": self.failed,
            "held": self.held,
            "delayed": self.delayed,
            "losses": self.link.losses,
        }


def aircraft_of(bank: ModelBank, testpoint: str | None) -> str | None:
    """The aircraft of ``testpoint`` in ``bank`` (None: no test point, or none named)."""
    named = [e.get("aircraft") for e in bank.entries if e["testpoint"] == testpoint]
    return str(named[0]) if named and named[0] else None


async def publish_raw(frames: Subscription[Frame], publisher: BusPublisher) -> None:
    """Every frame of ``frames`` onto ``raw``: its datagram, the announcement when due."""
    encoder = AnnouncingEncoder()
    async for frame in frames:
        for datagram in encoder.encode(frame):
            publisher.publish("raw", datagram)


def answer(
    live: LiveSession, action: str, data: bytes, operator_token: str, engineer_token: str = ""
) -> bytes:
    """The answer to a control request ``data`` (``{"token": ..., "body": {...}}``):
    ``{"status": 200, "body": ...}`` or ``{"status": code, "error": "<one line>"}``."""
    try:
        request = json.loads(data)
        if not isinstance(request, dict) or not isinstance(request.get("body", {}), dict):
            raise RequestError("a control request is a JSON object with a 'body' object")
        token = request.get("token")
        if token is not None and not isinstance(token, str):
            raise RequestError("the token must be a string")
        if action == "operator":
            body: dict[str, Any] = {
                "operator": is_operator(token, operator_token),
                "engineer": is_engineer(token, operator_token, engineer_token),
            }
            return messages.encode({"status": 200, "body": body})
        if action not in ACTIONS:
            raise RequestError(f"unknown action {action!r}", status=404)
        if not allowed(action, token, operator_token, engineer_token):
            log.warning(
                "engine: refused %s over the bus: %s", TITLES[action], refusal(token, action)
            )
            raise refused(action, token)
        raw = json.dumps(request.get("body", {})).encode()
        parsed = incoming.body(raw, "application/json", allowed=ACTIONS[action])
        log.info("engine: %s over the bus %s", TITLES[action], parsed or "")
        return messages.encode({"status": 200, "body": perform(live, action, parsed)})
    except json.JSONDecodeError:
        return messages.encode({"status": 400, "error": "a control request is JSON"})
    except RequestError as exc:
        return messages.encode({"status": exc.status, "error": str(exc)})


async def ensure_stream(client: Client, stream: str, history_s: float) -> None:
    """The JetStream stream of ``stream``, kept for ``history_s`` (made, or its age set)."""
    js = client.jetstream()
    config = dict(
        name=stream_name(stream),
        subjects=subjects(stream),
        max_age=history_s,
        storage=StorageType.FILE,
    )
    try:
        await js.add_stream(**config)  # type: ignore[arg-type]
    except BadRequestError:  # there already, kept otherwise
        await js.update_stream(**config)  # type: ignore[arg-type]


async def last_epoch(client: Client, stream: str) -> int:
    """The epoch of the latest session message on ``stream``'s JetStream stream (0: none)."""
    try:
        raw = await client.jetstream().get_last_msg(stream_name(stream), subject(stream, "session"))
    except NotFoundError:
        return 0
    return int(json.loads(raw.data or b"{}").get("epoch", 0))


async def run_engine(
    *,
    bank: ModelBank,
    url: str,
    stream: str,
    history_s: float,
    telemetry: TelemetryIn,
    operator_token: str | None = None,
    engineer_token: str | None = None,
    report_dir: Path | None = None,
    hard_copies: bool = True,
    announce: Callable[[str], None] = print,
    **options: Unpack[LiveOptions],
) -> None:
    """Run the engine until SIGINT or SIGTERM (see the module's docstring); its hard copies
    in ``report_dir`` unless ``hard_copies`` is False (or ``report_dir`` None).

    Raises
    ------
    BusError
        When the bus does not answer at start.
    """
    token, origin = resolve_operator_token(operator_token)
    engineer = resolve_operator_token(engineer_token, ENGINEER_TOKEN_ENV)
    pool: DataPool[Frame] = DataPool()
    stats = TelemetryStats()
    feed = TelemetryFeed(telemetry, pool, stats)  # a file that cannot be read: before the bus
    link = BusLink(url, name=f"overplot-engine-{stream}", announce=announce)
    client = await link.connect()
    await ensure_stream(client, stream, history_s)
    live = LiveSession(
        bank=bank, frames=pool, viewers=Broadcaster(), stats=stats,
        report_dir=report_dir if hard_copies else None, **options,
    )  # fmt: skip
    live.feed.epoch = await last_epoch(client, stream)  # this run's first epoch is the next
    live.feed.new_epoch(lambda _epoch: live.description())
    publisher = BusPublisher(link, stream, history_s)
    raw = pool.subscribe(maxsize=MAX_QUEUED)  # before the receivers: every frame they give
    live.feed.sinks.append(publisher)
    live.feed.refresh()  # the session the engine started with
    await feed.listen()

    async def control(msg: Msg) -> None:
        await msg.respond(
            answer(live, msg.subject.rsplit(".", 1)[-1], msg.data, token, engineer[0])
        )

    async def every(period_s: float, do: Callable[[], None]) -> None:
        while True:
            await asyncio.sleep(period_s)
            do()

    def status() -> None:
        body = live.status()
        body["bus"] = publisher.status() | {
            "aircraft": aircraft_of(bank, body.get("testpoint")),
            "printing": live.report_dir is not None,
        }
        publisher.publish("status", messages.encode(body))

    maneuvers = ManeuverAnswers(live.maneuvers)

    async def maneuver(msg: Msg) -> None:
        await maneuvers.respond(client, msg)

    await client.subscribe(control_subject(stream, "*"), cb=control)
    await client.subscribe(query_subject(stream, MANEUVER), cb=maneuver)
    tasks = [
        asyncio.create_task(live.run(), name="overplot-engine"),
        asyncio.create_task(publisher.run(), name="overplot-bus-publisher"),
        asyncio.create_task(publish_raw(raw, publisher), name="overplot-bus-raw"),
        asyncio.create_task(every(STATUS_INTERVAL_S, status), name="overplot-bus-status"),
        asyncio.create_task(every(history_s / 3, live.feed.refresh), name="overplot-bus-refresh"),
        asyncio.create_task(
            publish_maneuvers(live.maneuvers, publisher, history_s / 3),
            name="overplot-bus-maneuvers",
        ),
        asyncio.create_task(
            put_hard_copies(live.maneuvers, client.jetstream(), report_bucket(stream)),
            name="overplot-bus-hardcopies",
        ),
    ]
    if (play := feed.play(announce, then="the engine keeps running")) is not None:
        tasks.append(play)
    announce(f"overplot engine: stream {stream} on {url} (JetStream {stream_name(stream)}, "
             f"kept {history_s:g} s)")  # fmt: skip
    for line in feed.listening():
        announce(line)
    for role, (secret, where) in {"operator": (token, origin), "engineer": engineer}.items():
        announce(
            f"{role} token: {secret}" if where == "generated" else f"{role} token: from {where}"
        )
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    for signum in (signal.SIGINT, signal.SIGTERM):
        loop.add_signal_handler(signum, stop.set)
    try:
        await stop.wait()
    finally:
        feed.close()
        live.close()  # the recording is closed, the hard copies written
        for task in tasks[2:] + tasks[:1]:  # the publisher last: it publishes what they gave
            task.cancel()
        await publisher.drain(DRAIN_S)
        tasks[1].cancel()
        await asyncio.gather(*tasks, return_exceptions=True)
        publisher.close()
        with contextlib.suppress(NatsError, OSError):
            await client.flush(timeout=1)
        await link.close()
        announce(f"bus: published {publisher.published} messages, {publisher.failed} not "
                 "published (the bus was down)")  # fmt: skip
