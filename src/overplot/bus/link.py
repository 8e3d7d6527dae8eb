"""One connection to the bus (NATS), as the engine and a bus-fed display both hold it: the
bus must answer at start (one line otherwise), and once connected the client reconnects by
itself for as long as it runs; ``connected``, the losses and the outages (when the last began,
how long the last one lasted) are what the status reports.

Credentials (docs/bus.md, "The roles' credentials"): the user and password in the URL
(``nats://user:password@host:4222``), or, so that a password stays off the command line,
``OVERPLOT_BUS_USER`` and ``OVERPLOT_BUS_PASSWORD`` in the environment (the URL's win). The
URL is shown without its password. A publish the bus's permissions refuse comes back as an
error the client only logs; ``request`` turns it into ``BusDeniedError`` at once, rather than a
request that times out."""

from __future__ import annotations

import asyncio
import logging
import os
import re
import time
from collections.abc import Callable, Coroutine
from typing import Any
from urllib.parse import urlsplit

import nats
from nats.aio.client import Client
from nats.aio.msg import Msg
from nats.errors import Error as NatsError

from overplot.errors import OverplotError

log = logging.getLogger(__name__)

DEFAULT_PORT = 4222
PROBE_TIMEOUT_S = 2.0
RECONNECT_WAIT_S = 0.5
USER_VARIABLE = "OVERPLOT_BUS_USER"
PASSWORD_VARIABLE = "OVERPLOT_BUS_PASSWORD"
# nats-server's -ERR for a publish its permissions refuse (nats-py hands it to error_cb)
_DENIED = re.compile(r"permissions violation for publish to \W?([^\s\"']+)", re.IGNORECASE)


class BusError(OverplotError, ConnectionError):
    """The bus cannot be reached (or its address read), or refused the user."""


class BusDeniedError(OverplotError, PermissionError):
    """The bus's permissions refuse this connection's user a publish on ``subject``."""

    def __init__(self, subject: str) -> None:
        super().__init__(f"the bus refuses this user a publish on {subject}")
        self.subject = subject


def shown(url: str) -> str:
    """``url`` without its password (what the status and the messages show)."""
    parts = urlsplit(url)
    if parts.password is None:
        return url
    return parts._replace(netloc=f"{parts.username}:***@{parts.netloc.rsplit('@', 1)[1]}").geturl()


class BusLink:
    """The connection to ``url``; ``announce`` gets a line when it is lost and when it is
    back (the client's own errors are logged at debug level only, they repeat while down)."""

    def __init__(self, url: str, *, name: str, announce: Callable[[str], None]) -> None:
        self.url = shown(url)
        self.name = name
        self.announce = announce
        self.losses = 0
        self.lost_at: float | None = None  # Unix s the connection was lost; None while up
        self.last_gap_s: float | None = None  # how long the last outage lasted
        self.last_gap_end: float | None = None  # Unix s it ended
        self.on_back: list[Callable[[], Coroutine[Any, Any, None]]] = []  # run when reconnected
        self.denied = 0  # publishes the bus's permissions refused
        self._address = url
        self._client: Client | None = None
        self._waiting: dict[str, list[asyncio.Future[None]]] = {}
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
            When nothing answers at ``url``, or the bus refuses the user (one line).
        """
        parts = urlsplit(self._address)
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
        user: dict[str, str] = {}
        if parts.username is None and os.environ.get(USER_VARIABLE):
            user = {"user": os.environ[USER_VARIABLE],
                    "password": os.environ.get(PASSWORD_VARIABLE, "")}  # fmt: skip
        try:  # once, not retried: a wrong user or password is said at start, not retried for ever
            probe = await nats.connect(
                self._address, name=self.name, connect_timeout=PROBE_TIMEOUT_S,
                allow_reconnect=False, error_cb=self._error, **user,
            )  # fmt: skip
            await probe.close()
        except NatsError as exc:
            who = parts.username or user.get("user")
            why = str(exc).removeprefix("nats: ").strip("'")
            raise BusError(
                f"the bus at {self.url} refused the connection{f' of user {who}' if who else ''}: "
                f"{why}"
            ) from None
        self._client = await nats.connect(
            self._address,
            name=self.name,
            connect_timeout=PROBE_TIMEOUT_S,
            reconnect_time_wait=RECONNECT_WAIT_S,
            max_reconnect_attempts=-1,
            error_cb=self._error,
            disconnected_cb=self._lost,
            reconnected_cb=self._back,
            **user,
        )
        return self._client

    async def request(self, subject: str, data: bytes, *, timeout_s: float) -> Msg:
        """The reply to a request on ``subject``.

        Raises
        ------
        BusDeniedError
            At once, when the bus's permissions refuse this user the publish.
        nats.errors.TimeoutError, nats.errors.NoRespondersError
            As ``Client.request``.
        """
        denied: asyncio.Future[None] = asyncio.get_running_loop().create_future()
        self._waiting.setdefault(subject, []).append(denied)
        reply = asyncio.ensure_future(self.client.request(subject, data, timeout=timeout_s))
        try:
            either: list[asyncio.Future[Any]] = [reply, denied]
            await asyncio.wait(either, return_when=asyncio.FIRST_COMPLETED)
            if denied.done() and not reply.done():
                reply.cancel()
                raise BusDeniedError(subject)
            return await reply
        finally:
            self._waiting[subject].remove(denied)
            if not self._waiting[subject]:
                del self._waiting[subject]

    async def close(self) -> None:
        if self._client is not None and not self._client.is_closed:
            await self._client.close()

    async def _error(self, exc: Exception) -> None:
        if refused := _DENIED.search(str(exc)):
            self.denied += 1
            log.warning("bus %s: %s", self.url, str(exc).removeprefix("nats: "))
            for waiting in self._waiting.get(refused[1], []):
                if not waiting.done():
                    waiting.set_result(None)
            return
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
