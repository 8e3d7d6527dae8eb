"""The maneuver history over the bus (docs/bus.md, "Maneuvers and hard copies"): what
``GET /api/maneuvers`` and ``GET /api/maneuvers/{session}/{n}`` answer on a bus-fed display.

- The engine publishes the whole listing (``maneuver_history.ManeuverHistory.listing``, the
  rows as the embedded server lists them) on ``overplot.NAME.maneuvers`` when it changes (a
  maneuver ended, its hard copy was written) and every ``refresh_s``, so a display started
  late takes it as the subject's latest message and the stream never ages it out.
- A reopened maneuver's traces are read back from the engine's recording by the engine
  (``ManeuverHistory.frames``, the one code path of the embedded server), asked as a NATS
  request on ``overplot.NAME.query.maneuver``: any display may ask (a viewers-only bus user
  too), no token. The display could not serve them itself: it holds the last
  ``viewer_feed.HISTORY_S`` of the stream, no recording and no model bank.
"""

from __future__ import annotations

import asyncio
import json
import time
from typing import Any, Protocol, runtime_checkable

from nats.aio.client import Client
from nats.aio.msg import Msg

from overplot.server import messages
from overplot.server.maneuver_history import ManeuverHistory
from overplot.server.messages import RequestError

MANEUVER = "maneuver"  # the query's name: ``overplot.NAME.query.maneuver``
STATUS = "Overplot-Status"  # the answer's header: 200 and the view's bytes, else the error's
CHECK_S = 0.25  # how often the engine looks for a change in its listing


class Publishes(Protocol):
    def publish(self, kind: str, data: bytes) -> None: ...


@runtime_checkable
class RemoteHistory(Protocol):
    """The maneuver history of an engine elsewhere (``bus_display.BusFollower``)."""

    def maneuver_listing(self) -> list[dict[str, Any]]: ...

    async def maneuver_frames(self, session: str, number: int) -> bytes: ...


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


async def answer_maneuver(client: Client, history: ManeuverHistory, msg: Msg) -> None:
    """Answer a query ``{"session": S, "number": N}``: the view's bytes (``STATUS`` 200) or
    ``{"error": ...}`` under the error's status."""
    try:
        request = json.loads(msg.data)
        session, number = request["session"], request["number"]
        if not isinstance(session, str) or not isinstance(number, int):
            raise RequestError("a maneuver query is {session: string, number: integer}")
        data, code = history.frames(session, number), 200
    except (json.JSONDecodeError, KeyError, TypeError):
        data, code = messages.encode({"error": "a maneuver query is JSON"}), 400
    except RequestError as exc:
        data, code = messages.encode({"error": str(exc)}), exc.status
    await client.publish(msg.reply, data, headers={STATUS: str(code)})


def listing_of(data: bytes, stream: str) -> list[dict[str, Any]]:
    """The rows of a ``maneuvers`` message, their links to this display's ``stream``."""
    rows: list[dict[str, Any]] = json.loads(data)["maneuvers"]
    for row in rows:
        if row.get("frames"):
            row["frames"] += f"?stream={stream}"
    return rows


def frames_of(reply: Msg) -> bytes:
    """The view of a query's ``reply``, or its refusal (``RequestError``, its status)."""
    code = int((reply.headers or {}).get(STATUS, 502))
    if code != 200:
        raise RequestError(str(json.loads(reply.data).get("error")), status=code)
    return reply.data
