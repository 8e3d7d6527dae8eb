"""The maneuver history over the bus (docs/bus.md, "Maneuvers and hard copies"): what
``GET /api/maneuvers`` and ``GET /api/maneuvers/{session}/{n}`` answer on a bus-fed display.

- The engine publishes the whole listing (``maneuver_history.ManeuverHistory.listing``, the
  rows as the embedded server lists them) on ``overplot.NAME.maneuvers`` when it changes (a
  maneuver ended, its hard copy was written) and every ``refresh_s``, so a display started
  late takes it as the subject's latest message and the stream never ages it out.
- Each hard copy the engine's printer writes goes into the JetStream Object Store bucket of
  the stream (``bus.subjects.report_bucket``, ``put_hard_copies``); a bus-fed display lists
  and serves the hard copies from it (``GET /api/reports``, ``/reports/NAME``).
- A reopened maneuver's traces are read back from the engine's recording by the engine
  (``ManeuverHistory.frames``, the one code path of the embedded server), asked as a NATS
  request on ``overplot.NAME.query.maneuver``: any display may ask (a viewers-only bus user
  too), no token. The display could not serve them itself: it holds the last
  ``viewer_feed.HISTORY_S`` of the stream, no recording and no model bank. The view of a
  long maneuver is larger than a NATS message may be (nats-server's ``max_payload``, 1 MB by
  default: ~40 s at 40 Hz), so it goes in parts of ``PART_BYTES``: the answer's ``PARTS``
  header says how many, and the display asks for each (``{..., "part": k}``); the engine
  keeps the view it read last (``ManeuverAnswers``), so the recording is read once a view.
"""

from __future__ import annotations

import asyncio
import json
import time
from collections.abc import Awaitable, Callable
from typing import Any, Protocol, runtime_checkable

from nats.aio.client import Client
from nats.aio.msg import Msg
from nats.errors import Error as NatsError
from nats.js.client import JetStreamContext
from nats.js.errors import NotFoundError
from nats.js.object_store import ObjectStore

from overplot.server import messages
from overplot.server.maneuver_history import ManeuverHistory
from overplot.server.messages import RequestError

MANEUVER = "maneuver"  # the query's name: ``overplot.NAME.query.maneuver``
STATUS = "Overplot-Status"  # the answer's header: 200 and the view's bytes, else the error's
CHECK_S = 0.25  # how often the engine looks for a change in its listing
PARTS = "Overplot-Parts"  # the answer's header: how many parts the view is in
PART_BYTES = 512 * 1024  # a part of a view: well under nats-server's default max_payload, 1 MB


class Publishes(Protocol):
    def publish(self, kind: str, data: bytes) -> None: ...


@runtime_checkable
class RemoteHistory(Protocol):
    """The maneuver history of an engine elsewhere (``bus_display.BusFollower``)."""

    def maneuver_listing(self) -> list[dict[str, Any]]: ...

    async def maneuver_frames(self, session: str, number: int) -> bytes: ...


@runtime_checkable
class RemoteReports(Protocol):
    """The hard copies of an engine elsewhere, in its stream's bucket."""

    async def report_listing(self) -> list[dict[str, Any]]: ...

    def printing(self) -> bool: ...

    async def report(self, name: str) -> bytes: ...


async def publish_maneuvers(
    history: ManeuverHistory, publisher: Publishes, refresh_s: float
) -> None:
    """``history``'s listing onto ``maneuvers``: when it changes, and every ``refresh_s``."""
    last, last_at = b"", 0.0
    while True:
        body = messages.encode({"maneuvers": history.listing()})
        if body != last or time.monotonic() - last_at >= refresh_s:
            publisher.publish("maneuvers", body)
            last, last_at = body, time.monotonic()
        await asyncio.sleep(CHECK_S)


class ManeuverAnswers:
    """The engine's answers to the maneuver queries of ``history`` (the module's docstring)."""

    def __init__(self, history: ManeuverHistory, part_bytes: int = PART_BYTES) -> None:
        self.history = history
        self.part_bytes = part_bytes
        self._last: tuple[tuple[str, int], bytes] | None = None  # the view read last

    def view(self, session: str, number: int) -> bytes:
        if self._last is None or self._last[0] != (session, number):
            self._last = ((session, number), self.history.frames(session, number))
        return self._last[1]

    def answer(self, data: bytes) -> tuple[bytes, dict[str, str]]:
        """The answer to a query ``{"session": S, "number": N, "part": k}`` (``part`` 0 when
        not given): part ``k`` of the view (``STATUS`` 200, ``PARTS`` their number), or
        ``{"error": ...}`` under the error's status."""
        try:
            request = json.loads(data)
            session, number = request["session"], request["number"]
            part = request.get("part", 0)
            if not isinstance(session, str) or not all(isinstance(n, int) for n in (number, part)):
                raise RequestError("a maneuver query is {session: string, number: integer}")
            view = self.view(session, number)
            parts = max(1, -(-len(view) // self.part_bytes))
            if not 0 <= part < parts:
                raise RequestError(f"the view has {parts} parts, no part {part}", status=404)
            chunk = view[part * self.part_bytes : (part + 1) * self.part_bytes]
            return chunk, {STATUS: "200", PARTS: str(parts)}
        except (json.JSONDecodeError, KeyError, TypeError, AttributeError):
            return messages.encode({"error": "a maneuver query is JSON"}), {STATUS: "400"}
        except RequestError as exc:
            return messages.encode({"error": str(exc)}), {STATUS: str(exc.status)}

    async def respond(self, client: Client, msg: Msg) -> None:
        data, headers = self.answer(msg.data)
        await client.publish(msg.reply, data, headers=headers)


Ask = Callable[[bytes], Awaitable[Msg]]


async def fetch_view(ask: Ask, session: str, number: int) -> bytes:
    """A maneuver's view from the engine, part after part (``ask``: one request's reply), or
    its refusal (``RequestError``, its status)."""
    query = {"session": session, "number": number}
    first = await ask(messages.encode(query))
    chunks = [frames_of(first)]
    parts = int((first.headers or {}).get(PARTS, 1))
    for part in range(1, parts):
        chunks.append(frames_of(await ask(messages.encode(query | {"part": part}))))
    return b"".join(chunks)


async def bucket(js: JetStreamContext, name: str, *, make: bool = False) -> ObjectStore | None:
    """The object store ``name`` (None: not there, unless ``make``: made)."""
    try:
        return await js.object_store(name)
    except NotFoundError:
        return await js.create_object_store(name) if make else None


async def put_hard_copies(history: ManeuverHistory, js: JetStreamContext, name: str) -> None:
    """Every hard copy ``history``'s printer wrote, into the bucket ``name`` once (retried
    while the bus is down)."""
    put: set[str] = set()
    store = None
    while True:
        await asyncio.sleep(CHECK_S)
        try:
            store = store or await bucket(js, name, make=True)
            for path in history.printed():
                if path.name not in put and store is not None:
                    await store.put(path.name, path.read_bytes())
                    put.add(path.name)
        except (NatsError, TimeoutError, OSError):
            continue


async def list_bucket(js: JetStreamContext, name: str, stream: str) -> list[dict[str, Any]]:
    """The hard copies in bucket ``name`` as ``GET /api/reports`` lists a folder's (newest
    first), their links to this display's ``stream``."""
    store = await bucket(js, name)
    try:
        infos = [] if store is None else await store.list(ignore_deletes=True)
    except NotFoundError:  # an empty bucket
        infos = []
    found = [
        {
            "name": info.name,
            "size_bytes": info.size,
            "modified": (info.mtime or "")[:19] + "+00:00",  # as reports.list_reports
            "url": f"/reports/{info.name}?stream={stream}",
        }
        for info in infos
        if info.name and info.name.endswith(".pdf")
    ]
    return sorted(found, key=lambda r: (r["modified"], r["name"]), reverse=True)


async def fetch_report(js: JetStreamContext, name: str, report: str) -> bytes:
    """The hard copy ``report`` of bucket ``name`` (``RequestError`` 404: none)."""
    store = await bucket(js, name) if report.endswith(".pdf") else None
    try:
        if store is not None and (data := (await store.get(report)).data):
            return data
    except NotFoundError:
        pass
    raise RequestError(f"no hard copy {report[:80]!r}", status=404)


def listing_of(data: bytes, stream: str) -> list[dict[str, Any]]:
    """The rows of a ``maneuvers`` message, their links to this display's ``stream``."""
    rows: list[dict[str, Any]] = json.loads(data)["maneuvers"]
    for row in rows:
        for link in ("frames", "report"):
            if row.get(link):
                row[link] += f"?stream={stream}"
    return rows


def frames_of(reply: Msg) -> bytes:
    """The view of a query's ``reply``, or its refusal (``RequestError``, its status)."""
    code = int((reply.headers or {}).get(STATUS, 502))
    if code != 200:
        raise RequestError(str(json.loads(reply.data).get("error")), status=code)
    return reply.data
