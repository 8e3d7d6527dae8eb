"""One connection to the bus (NATS), as the engine and a bus-fed display both hold it: the
bus must answer at start (one line otherwise), and once connected the client reconnects by
itself for as long as it runs; ``connected``, the losses and the outages (when the last began,
how long the last one lasted) are what the status reports."""

from __future__ import annotations

import asyncio
import logging
import time
from collections.abc import Callable, Coroutine
from typing import Any
from urllib.parse import urlsplit

import nats
from nats.aio.client import Client

from overplot.errors import OverplotError

log = logging.getLogger(__name__)

DEFAULT_PORT = 4222
PROBE_TIMEOUT_S = 2.0
RECONNECT_WAIT_S = 0.5


class BusError(OverplotError, ConnectionError):
    """The bus cannot be reached (or its address read)."""


class BusLink:
    """The connection to ``url``; ``announce`` gets a line when it is lost and when it is
    back (the client's own errors are logged at debug level only, they repeat while down)."""

    def __init__(self, url: str, *, name: str, announce: Callable[[str], None]) -> None:
        self.url = url
        self.name = name
        self.announce = announce
        self.losses = 0
        self.lost_at: float | None = None  # Unix s the connection was lost; None while up
        self.last_gap_s: float | None = None  # how long the last outage lasted
        self.last_gap_end: float | None = None  # Unix s it ended
        self.on_back: list[Callable[[], Coroutine[Any, Any, None]]] = []  # run when reconnected
        self._client: Client | None = None
        self._tasks: set[asyncio.Task[None]] = set()

    @property
    def client(self) -> Client:
        if self._client is None:
            raise RuntimeError("the bus is not connected: await connect() first")
        return self._client

    @property
    def connected(self) -> bool:
        return self._client is not None and self._client.is_connected

    async def connect(self) -> Client:
        """Connect, once the bus answers.

        Raises
        ------
        BusError
            When nothing answers at ``url`` (one line naming it).
        """
        parts = urlsplit(self.url)
        if parts.scheme != "nats" or not parts.hostname:
            raise BusError(f"the bus address {self.url!r} is not nats://HOST:PORT")
        port = parts.port or DEFAULT_PORT
        try:  # the client retries for ever once told to reconnect: ask the server first
            _, writer = await asyncio.wait_for(
                asyncio.open_connection(parts.hostname, port), PROBE_TIMEOUT_S
            )
            writer.close()
        except (OSError, TimeoutError) as exc:
            why = exc.strerror if isinstance(exc, OSError) and exc.strerror else "no answer"
            raise BusError(f"cannot reach the bus at {self.url}: {why}") from None
        self._client = await nats.connect(
            self.url,
            name=self.name,
            connect_timeout=PROBE_TIMEOUT_S,
            reconnect_time_wait=RECONNECT_WAIT_S,
            max_reconnect_attempts=-1,
            error_cb=self._error,
            disconnected_cb=self._lost,
            reconnected_cb=self._back,
        )
        return self._client

    async def close(self) -> None:
        if self._client is not None and not self._client.is_closed:
            await self._client.close()

    async def _error(self, exc: Exception) -> None:
        log.debug("bus %s: %s", self.url, exc)

    async def _lost(self) -> None:
        if self._client is not None and self._client.is_closed:
            return  # closed on purpose
        self.losses += 1
        self.lost_at = time.time()
        self.announce(f"bus: lost {self.url}; reconnecting")

    async def _back(self) -> None:
        now = time.time()
        if self.lost_at is not None:
            self.last_gap_s, self.last_gap_end = now - self.lost_at, now
        self.lost_at = None
        gap = "" if self.last_gap_s is None else f" after {self.last_gap_s:.1f} s"
        self.announce(f"bus: reconnected to {self.url}{gap}")
        for then in self.on_back:  # in tasks of their own: the client finishes reconnecting
            task = asyncio.create_task(then(), name=f"{self.name}-back")
            self._tasks.add(task)
            task.add_done_callback(self._tasks.discard)

    def down_s(self) -> float | None:
        """How long the connection has been down, None while up."""
        return None if self.lost_at is None else time.time() - self.lost_at
