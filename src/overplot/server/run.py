"""Running the display: uvicorn serving the app, with the UDP receivers that publish the
telemetry into the data pool, all in one event loop.

- ``serve(...)`` is what ``overplot serve`` (and ``overplot demo``) call: it blocks until
  Ctrl-C (or until ``stop`` is set) and prints where to point a browser.
- ``DisplayServer`` does the same inside a running event loop (``await start()``,
  ``await stop()``); ``ServerThread`` runs one in a thread of its own, for tests, benchmarks
  and a demo whose main thread flies the simulator.
- ``resolve_operator_token`` (of ``tokens``) and ``demo_bank`` give the defaults of the command
  line.

The telemetry is a ``sources.TelemetryIn`` (the UDP receivers, a file played as the stream,
the channel map), opened into the pool by ``telemetry_feed.TelemetryFeed`` as the bus's engine
opens it: a file (``--replay``) is played at the pace of its source time
(``telemetry/replay.py``, the one pacing clock), so the page shows it as a live stream; when
it ends the server keeps serving.
"""

from __future__ import annotations

import asyncio
import logging
import socket
import threading
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Unpack

import uvicorn
from starlette.applications import Starlette

from overplot.bank.bank import ModelBank
from overplot.bank.cache import demo_bank as cached_demo_bank
from overplot.pool import DataPool
from overplot.server.app import create_app
from overplot.server.display import Display
from overplot.server.live_options import LiveOptions
from overplot.server.telemetry_feed import TelemetryFeed
from overplot.server.tokens import (
    ENGINEER_TOKEN_ENV,
    announce_tokens,
    resolve_operator_token,
)
from overplot.telemetry.frame import Frame
from overplot.telemetry.receiver import UdpReceiver
from overplot.telemetry.sources import NO_TELEMETRY, TelemetryIn

log = logging.getLogger(__name__)

SEND_BUFFER_BYTES = 64 * 1024  # per connection (the kernel doubles it): about 2 s of frames


def demo_bank(cache_dir: Path | None = None) -> ModelBank:
    """The demonstration aircraft's model bank, built on first use and cached
    (``overplot.bank.cache``)."""
    return ModelBank(cached_demo_bank(cache_dir))


@dataclass
class DisplayServer:
    """The app on uvicorn plus the UDP receivers, in the running event loop.

    Parameters
    ----------
    app
        From ``create_app``.
    host, port
        Where the web display listens (port 0: any free port; see ``url``).
    telemetry
        What is published into the app's data pool: receivers opened at ``start`` (on
        ``telemetry.host``), the file played from then on (``announce`` says when it has
        ended).
    """

    app: Starlette
    host: str = "127.0.0.1"
    port: int = 8040
    telemetry: TelemetryIn = NO_TELEMETRY
    announce: Callable[[str], None] = log.info
    _feed: TelemetryFeed | None = None
    _server: uvicorn.Server | None = None
    _task: asyncio.Task[None] | None = None
    _bound: tuple[str, int] | None = None

    @property
    def display(self) -> Display:
        display: Display = self.app.state.display
        return display

    @property
    def receivers(self) -> dict[str, UdpReceiver]:
        """The receivers by name (``udp``, ``ch10-udp``), once started."""
        return {} if self._feed is None else self._feed.receivers

    @property
    def url(self) -> str:
        """``http://host:port/`` as bound (after ``start``)."""
        if self._bound is None:
            raise RuntimeError("the display server is not started")
        return f"http://{self._bound[0]}:{self._bound[1]}/"

    async def start(self) -> None:
        """Open the receivers (and the file to replay), bind the web port and serve until
        ``stop``.

        Raises
        ------
        DecodeError
            For a file to replay that cannot be read (before anything is bound).
        """
        if not self.telemetry.opens_nothing:  # a display of several streams has no one pool
            self._feed = TelemetryFeed(self.telemetry, self.display.pool, self.display.stats)
            await self._feed.listen()
        sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        # The connections inherit a fixed send buffer: the kernel would otherwise grow it to
        # megabytes for a viewer that stopped reading, and hand it seconds-old frames when it
        # reads again. With this bound it is the viewer's own latest-only queue that decides.
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, SEND_BUFFER_BYTES)
        # And no Nagle: a frame written while the page's TCP acknowledgement of the one before
        # is still delayed (up to 40 ms, as the page's own small acks keep it waiting) would
        # wait for it. Measured: p95 from datagram to page 30 ms with Nagle, 2 ms without.
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        try:
            sock.bind((self.host, self.port))
        except OSError as exc:
            sock.close()
            self._close_receivers()
            raise OSError(f"cannot listen on {self.host}:{self.port}: {exc.strerror}") from None
        self._bound = sock.getsockname()[:2]
        config = uvicorn.Config(
            self.app,
            ws="websockets-sansio",
            lifespan="on",
            log_level="warning",
            ws_max_size=64 * 1024,
            ws_per_message_deflate=False,  # frames are small; compressing each costs CPU
            timeout_graceful_shutdown=2,
        )
        self._server = uvicorn.Server(config)
        self._task = asyncio.create_task(self._server.serve(sockets=[sock]))
        while not self._server.started:
            if self._task.done():
                await self._task  # raises what stopped it
                raise RuntimeError("the display server stopped while starting")
            await asyncio.sleep(0.01)
        if self._feed is not None:
            self._feed.play(self.announce, then="the display keeps serving")

    @property
    def running(self) -> bool:
        return self._task is not None and not self._task.done()

    async def wait(self) -> None:
        """Until the server stops (Ctrl-C, or ``stop``)."""
        if self._task is not None:
            await self._task

    async def stop(self) -> None:
        """Stop serving (viewers are disconnected) and close the receivers."""
        if self._server is not None and self._task is not None:
            self._server.should_exit = True
            await self._task
        self._close_receivers()

    def _close_receivers(self) -> None:
        if self._feed is not None:
            self._feed.close()

    def listening(self) -> list[str]:
        """The lines saying where each receiver listens."""
        return [] if self._feed is None else self._feed.listening()

    def udp_address(self, name: str = "udp") -> tuple[str, int]:
        """Where receiver ``name`` (``udp`` or ``ch10-udp``) listens."""
        return self.receivers[name].local_address


def serve(
    *,
    bank: ModelBank,
    frames: DataPool[Frame] | None = None,
    telemetry: TelemetryIn = NO_TELEMETRY,
    host: str = "127.0.0.1",
    port: int = 8040,
    operator_token: str | None = None,
    engineer_token: str | None = None,
    report_dir: Path = Path("out/reports"),
    hard_copies: bool = True,
    announce: Callable[[str], None] = print,
    stop: threading.Event | None = None,
    **options: Unpack[LiveOptions],
) -> None:
    """Serve the display until Ctrl-C (or until ``stop`` is set): what ``overplot serve``
    runs. ``frames`` is the data pool to display (a new one when None), fed by
    ``telemetry`` (its receivers, its file); ``host`` and ``port`` are the web display's;
    ``operator_token`` None
    takes ``OVERPLOT_OPERATOR_TOKEN`` or makes one (``engineer_token`` the same with
    ``OVERPLOT_ENGINEER_TOKEN``). ``announce`` gets the lines to show the
    user (the URL; the token if generated; the replay's end). The other options are
    ``create_app``'s (and, through it, the live session's).

    Raises
    ------
    OSError
        When the port is taken (one line naming it).
    """
    token, origin = resolve_operator_token(operator_token)
    engineer = resolve_operator_token(engineer_token, ENGINEER_TOKEN_ENV)
    app = create_app(
        bank=bank,
        frames=frames if frames is not None else DataPool(),
        operator_token=token,
        engineer_token=engineer[0],
        report_dir=report_dir,
        hard_copies=hard_copies,
        **options,
    )
    server = DisplayServer(
        app,
        host=host,
        port=port,
        telemetry=telemetry,
        announce=announce,
    )

    async def main() -> None:
        await server.start()
        announce(f"overplot display: {server.url} (watch)")
        for line in server.listening():
            announce(line)
        if telemetry.replay_path is not None:
            announce(f"telemetry replay: {telemetry.replay_path} at {telemetry.replay_speed:g}x")
        announce_tokens(announce, server.url, {"operator": (token, origin), "engineer": engineer})
        if stop is not None:
            while not stop.is_set() and server.running:
                await asyncio.sleep(0.1)
            await server.stop()
        else:
            await server.wait()
            server._close_receivers()

    asyncio.run(main())


class ServerThread:
    """A ``DisplayServer`` in a thread with its own event loop (tests, benchmarks, a demo
    whose main thread is busy). ``start()`` returns when it serves; ``stop()`` joins it."""

    def __init__(self, app: Starlette, **options: object) -> None:
        self._options = options
        self.app = app
        self.server: DisplayServer | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._ready = threading.Event()
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="overplot-display", daemon=True)

    @property
    def url(self) -> str:
        assert self.server is not None
        return self.server.url

    def _run(self) -> None:
        async def main() -> None:
            self.server = DisplayServer(self.app, **self._options)  # type: ignore[arg-type]
            self._loop = asyncio.get_running_loop()
            try:
                await self.server.start()
            finally:
                self._ready.set()
            await self.server.wait()
            self.server._close_receivers()

        try:
            asyncio.run(main())
        except BaseException as exc:  # handed to start() or stop() in the caller's thread
            self._error = exc
            self._ready.set()

    def start(self, timeout_s: float = 10.0) -> ServerThread:
        self._thread.start()
        if not self._ready.wait(timeout_s):
            raise TimeoutError(f"the display server did not start in {timeout_s} s")
        if self._error is not None:
            raise self._error
        return self

    def call(self, fn: Callable[[], object]) -> None:
        """Run ``fn`` in the server's event loop thread (where the engine lives)."""
        assert self._loop is not None
        self._loop.call_soon_threadsafe(fn)

    def stop(self, timeout_s: float = 10.0) -> None:
        if self.server is not None and self.server._server is not None and self._loop is not None:
            self._loop.call_soon_threadsafe(setattr, self.server._server, "should_exit", True)
        self._thread.join(timeout_s)
        if self._thread.is_alive():
            raise TimeoutError(f"the display server did not stop in {timeout_s} s")
