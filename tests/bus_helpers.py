"""The bus tests' helpers (issue 17, docs/bus.md): a real ``nats-server`` with JetStream in a
temporary folder on a free loopback port, ``overplot engine``, ``serve --bus`` and ``sim``
as subprocesses whose output lines are read with bounded waits, plain HTTP calls, what a
stream holds read back by a JetStream client of the tests' own, and a websocket viewer that
keeps every message as the bytes it was sent.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import socket
import threading
from collections.abc import Iterator
from functools import partial
from pathlib import Path
from typing import Any

import nats
import nats.js.errors
from nats.js.api import DeliverPolicy
from websockets.sync.client import ClientConnection

from overplot.bank.bank import ModelBank
from processes import Process, free_port, get, post, status, until  # noqa: F401  (the bus tests import them from here)

TESTPOINT = "DEMO-TP1-600FPS-H10K"
TOKEN = "bus-operator-token"
NATS_SERVER = "/usr/sbin/nats-server"


def start_nats(
    folder: Path,
    *,
    port: int | None = None,
    config: Path | None = None,
    env: dict[str, str] | None = None,
) -> tuple[str, Process]:
    """nats-server with JetStream stored in ``folder``, on ``port`` (else a free loopback
    port), ready: started again on the same port and folder, it keeps its streams; with
    ``config``, started with it (its store: ``OVERPLOT_JETSTREAM_DIR``, set to ``folder``)."""
    port = port or free_port()
    if config is None:
        args = ["-js", "-sd", str(folder)]
    else:
        args, env = ["-c", str(config)], {**(env or {}), "OVERPLOT_JETSTREAM_DIR": str(folder)}
    server = Process([*args, "-a", "127.0.0.1", "-p", str(port)], folder / "nats.log",
                     command=[NATS_SERVER], env=env)  # fmt: skip

    def answers() -> bool:
        with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), 0.5):
            return True
        return False

    until(answers, timeout_s=10, say="nats-server answers")
    return f"nats://127.0.0.1:{port}", server


def start_engine(
    bank: ModelBank,
    url: str,
    folder: Path,
    *extra: str,
    testpoint: str = TESTPOINT,
    env: dict[str, str] | None = None,
) -> tuple[Process, int]:
    """``overplot engine`` on ``url``, its UDP receiver on a free port (returned), its logs
    and hard copies in ``folder``."""
    engine = Process(
        ["engine", "--bus", url, "--udp", "0", "--models", str(bank.folder), "--token", TOKEN,
         "--testpoint", testpoint, "--reports", str(folder / "reports"), *extra],
        folder / "engine.stderr", env=env,
    )  # fmt: skip
    port = int(
        engine.wait_line(r"^telemetry udp: listening on 127\.0\.0\.1:(\d+)$", timeout_s=60)[1]
    )
    return engine, port


def recording_engine(
    stack: contextlib.ExitStack, bank: ModelBank, folder: Path
) -> tuple[str, Process, int]:
    """nats-server and an ``overplot engine`` recording into ``folder / "rec"``, both stopped
    by ``stack``: the bus's address, the engine and its UDP port."""
    url, server = start_nats(folder)
    stack.callback(server.stop)
    engine, port = start_engine(bank, url, folder, "--record", str(folder / "rec"))
    stack.callback(engine.stop)
    return url, engine, port


def start_display(
    url: str, stream: str | None, log: Path, *more: str, env: dict[str, str] | None = None
) -> tuple[Process, str]:
    """``overplot serve --bus url``: of ``stream`` (and the ``more`` of ``--stream X ...``),
    None: every stream; the page's address."""
    streams = [] if stream is None else ["--stream", stream]
    display = Process(["serve", "--bus", url, *streams, *more, "--port", "0"], log, env=env)
    address = display.wait_line(r"^overplot display: (http://127\.0\.0\.1:\d+/) ", timeout_s=60)[1]
    return display, address


def sim(port: int, log: Path, *extra: str, script: str = "x29-fig6") -> Process:
    """``script`` (x29-fig6: 22 s, trimmed and quiet until 5 s) streamed in real time to
    ``port``."""
    return Process(["sim", "--script", script, "--udp", f"127.0.0.1:{port}", *extra], log)


def published(url: str, stream: str) -> list[tuple[str, bytes]]:
    """What the stream holds now, in order, read by a JetStream client of the test's own."""

    async def read() -> list[tuple[str, bytes]]:
        client = await nats.connect(url)
        try:
            js = client.jetstream()
            info = await js.stream_info("OVERPLOT_" + stream.upper().replace("-", "_"))
            sub = await js.subscribe(
                f"overplot.{stream}.*", ordered_consumer=True, deliver_policy=DeliverPolicy.ALL
            )
            out = []
            while not out or out[-1][0] < info.state.last_seq:  # the engine publishes on
                msg = await sub.next_msg(timeout=5.0)
                out.append((msg.metadata.sequence.stream, msg.subject.rsplit(".", 1)[1], msg.data))
            return [(kind, data) for _, kind, data in out]
        finally:
            await client.close()

    return asyncio.run(read())


def stream_messages(url: str, stream: str) -> int:
    """How many messages the stream holds now (0: no such stream yet)."""

    async def count() -> int:
        client = await nats.connect(url)
        try:
            info = await client.jetstream().stream_info(
                "OVERPLOT_" + stream.upper().replace("-", "_")
            )
            return int(info.state.messages)
        except nats.js.errors.NotFoundError:
            return 0
        finally:
            await client.close()

    return asyncio.run(count())


def frames_since_session(held: list[tuple[str, bytes]]) -> list[bytes]:
    last = max(i for i, (kind, _) in enumerate(held) if kind == "session")
    return [data for kind, data in held[last:] if kind in ("frames", "paired")]


class Viewer:
    """A websocket viewer keeping every message as the bytes it was sent."""

    def __init__(self, socket_: ClientConnection) -> None:
        self._socket = socket_
        self.raw: list[bytes] = []
        self._lock = threading.Lock()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        with contextlib.suppress(Exception):  # the connection closing ends the reader
            for data in self._socket:
                with self._lock:
                    self.raw.append(data if isinstance(data, bytes) else data.encode())

    def of(self, kind: str) -> list[bytes]:
        with self._lock:
            return [m for m in self.raw if json.loads(m)["type"] == kind]

    def close(self) -> None:
        self._socket.close()
        self._reader.join(5)


OTHER_TESTPOINT = "DEMO-TP2-500FPS-H05K"  # the demo bank's other test point, another condition
STREAMS = {"alpha": TESTPOINT, "bravo": OTHER_TESTPOINT}  # two engines, one a test point
FEED_SCRIPT = "x29-demo"  # 34 s of flight, long enough for the tests on a running pair


@contextlib.contextmanager
def two_streams(bank: ModelBank, folder: Path) -> Iterator[dict[str, Any]]:
    """nats-server; ``every``, a display of every stream started before there is any (its
    first answers kept as ``early``); an engine per ``STREAMS`` fed by its own ``overplot
    sim`` (each at its test point's condition: no frame of one is a frame of the other);
    ``two``, a display of ``--stream alpha --stream bravo``; all stopped on the way out."""
    with contextlib.ExitStack() as stack:
        url, server = start_nats(folder)
        stack.callback(server.stop)
        every_process, every = start_display(url, None, folder / "every.stderr")
        stack.callback(every_process.stop)
        early = {"streams": get(every, "api/streams"), "status": get(every, "api/status")}
        engines: dict[str, Process] = {}
        ports: dict[str, int] = {}
        for name, testpoint in STREAMS.items():
            (folder / name).mkdir()
            engines[name], ports[name] = start_engine(
                bank, url, folder / name, "--stream", name, "--no-reports", testpoint=testpoint
            )
            stack.callback(engines[name].stop)
        two_process, two = start_display(url, "alpha", folder / "two.stderr", "--stream", "bravo")
        stack.callback(two_process.stop)
        for name, testpoint in STREAMS.items():
            flying = sim(ports[name], folder / f"sim-{name}.stderr", "--models", str(bank.folder),
                         "--testpoint", testpoint, script=FEED_SCRIPT)  # fmt: skip
            stack.callback(flying.stop)
        for address in (every, two):
            for name in STREAMS:
                until(partial(flowing, address, name), timeout_s=60,
                      say=f"{name}'s frames reach {address}")  # fmt: skip
        yield {"url": url, "every": every, "two": two, "early": early, "engines": engines,
               "every_process": every_process}  # fmt: skip


def flowing(url: str, stream: str) -> bool:
    """The display at ``url`` shows ``stream`` and has taken 80 of its frames."""
    code, body = get(url, f"api/status?stream={stream}")
    return code == 200 and body["telemetry"]["frames_accepted"] >= 80


def stream_status(url: str, stream: str) -> dict[str, Any]:
    code, body = get(url, f"api/status?stream={stream}")
    assert code == 200, body
    return body
