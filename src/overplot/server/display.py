"""What the routes and the viewers' websocket share: the ``Display`` that ``app.create_app``
puts in ``app.state.display``, and ``display_of`` a request or a websocket.

What feeds a display is its ``host``: the live session in this process (``live``), or a
follower of the bus (``bus_display``), which also carries the operator's actions to the
engine (``remote``). Several streams behind one app (``bus_streams``) are a ``DisplaySet``:
a display each, chosen by the connection's ``?stream=NAME``."""

from __future__ import annotations

import asyncio
import hmac
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from starlette.requests import HTTPConnection

from overplot.bank.bank import ModelBank
from overplot.pool import DataPool
from overplot.server.fanout import Broadcaster
from overplot.server.live import LiveSession
from overplot.server.telemetry_stats import Source, TelemetryStats
from overplot.telemetry.frame import Frame


class FeedHost(Protocol):
    """What feeds the display's viewers: run from the app's startup, closed at its end."""

    async def run(self) -> None: ...

    def close(self) -> None: ...

    def status(self) -> dict[str, Any]: ...

    def history(self) -> bytes: ...

    def description(self) -> dict[str, Any]: ...


class Remote(Protocol):
    """The engine elsewhere, that the operator's actions go to with the token given."""

    async def request(
        self, action: str, parsed: dict[str, Any], token: str | None
    ) -> dict[str, Any]: ...


class DisplaySet(Protocol):
    """Several displays behind one app, one a stream; it runs their hosts itself."""

    async def run(self) -> None: ...

    def close(self) -> None: ...

    def choose(self, name: str | None) -> Display:
        """The display of stream ``name`` (None: the first); ``RequestError`` 404 if none."""
        ...

    def listing(self) -> dict[str, Any]:
        """The body of ``GET /api/streams``."""
        ...


ENGINE_LIVE_S = 2.0  # the engine publishes its status 4 times a second: 8 missed, not live


def stream_entry(display: Display) -> dict[str, Any]:
    """``display``'s entry in ``GET /api/streams``: its ``stream`` (None: the engine runs in
    this process), its ``testpoint``, its engine's ``aircraft`` (on the bus), and whether its
    engine is ``live`` (here: always; on the bus: its status came in the last
    ``ENGINE_LIVE_S``)."""
    status = display.host.status()
    bus = status.get("bus")
    if bus is None:
        return {"stream": None, "testpoint": status.get("testpoint"), "live": True}
    age_s = bus.get("engine_age_s")
    return {
        "stream": bus["stream"],
        "testpoint": status.get("testpoint"),
        "aircraft": (bus.get("engine") or {}).get("aircraft"),  # its test point's, by its engine
        "live": age_s is not None and age_s < ENGINE_LIVE_S,
    }


def is_operator(token: str | None, operator_token: str) -> bool:
    """The one rule for the operator's actions, over HTTP and over the bus (and, with the
    engineer's token, for the engineers': ``is_engineer``)."""
    if token is None or not operator_token:  # no token set: nobody is the operator
        return False
    return hmac.compare_digest(token.encode(), operator_token.encode())


def is_engineer(token: str | None, operator_token: str, engineer_token: str) -> bool:
    """The engineer's role (markers): the engineer's token, or the operator's, who is an
    engineer too; each checked by ``is_operator``'s rule."""
    return is_operator(token, engineer_token) or is_operator(token, operator_token)


@dataclass
class Display:
    """Everything the routes share: the bank, the data pool, what feeds the viewers (the live
    session here, or the bus and the engine elsewhere), the viewers, the telemetry counters,
    the report folder, the operator's token, and the refusals."""

    bank: ModelBank | None
    pool: DataPool[Frame]
    host: FeedHost
    live: LiveSession | None  # None: the engine is elsewhere (``remote``)
    remote: Remote | None
    viewers: Broadcaster
    stats: TelemetryStats
    report_dir: Path
    operator_token: str
    status_interval_s: float
    engineer_token: str = ""  # "": only the operator is an engineer
    bad_messages: int = 0
    refused_actions: int = 0
    _tasks: list[asyncio.Task[None]] = field(default_factory=list)

    def add_source(self, source: Source) -> None:
        """Report a telemetry input's counters in the status (e.g. a UDP receiver)."""
        self.stats.add_source(source)

    def status(self) -> dict[str, Any]:
        """The body of ``GET /api/status``: the engine's half, then the viewers'."""
        out = self.host.status()
        out |= {
            "viewers": len(self.viewers),
            "viewer_queues": self.viewers.stats(),
            "refused_actions": self.refused_actions,
            "bad_messages": self.bad_messages,
            "server_time": time.time(),
        }
        return out

    def is_operator(self, token: str | None) -> bool:
        return is_operator(token, self.operator_token)

    def is_engineer(self, token: str | None) -> bool:
        return is_engineer(token, self.operator_token, self.engineer_token)


def display_of(connection: HTTPConnection) -> Display:
    """The display a request or a websocket belongs to: of several, its ``?stream=``'s."""
    streams: DisplaySet | None = getattr(connection.app.state, "streams", None)
    if streams is not None:
        return streams.choose(connection.query_params.get("stream"))
    display: Display = connection.app.state.display
    return display
