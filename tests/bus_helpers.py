"""The bus tests' helpers (tests/server/test_bus_*.py): a real ``nats-server`` with JetStream in
a temporary folder on a loopback port, ``overplot engine``, ``overplot serve --bus`` and
``overplot sim`` as subprocesses whose stdout lines are read by a thread (so every wait is
bounded), their HTTP API, and a websocket viewer that keeps the bytes it was sent."""

from __future__ import annotations

import contextlib
import json
import os
import queue
import re
import signal
import socket
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from collections.abc import Callable
from pathlib import Path
from typing import Any

from websockets.sync.client import ClientConnection

from overplot.bank.bank import ModelBank

TESTPOINT = "DEMO-TP1-600FPS-H10K"
TOKEN = "bus-operator-token"
NATS_SERVER = "/usr/sbin/nats-server"


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def until(what: Callable[[], Any], *, timeout_s: float, say: str) -> Any:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if got := what():
            return got
        time.sleep(0.05)
    raise AssertionError(f"{say} within {timeout_s} s")


class Process:
    """An ``overplot`` command (or nats-server) in a subprocess; its stdout lines are read by
    a thread so that waiting for one is bounded."""

    def __init__(self, args: list[str], log: Path, *, command: list[str] | None = None) -> None:
        env = {**os.environ, "PYTHONUNBUFFERED": "1"}
        env.pop("OVERPLOT_OPERATOR_TOKEN", None)
        self.log = log
        self.lines: list[str] = []
        with log.open("wb") as stderr:
            self.process = subprocess.Popen(
                [*(command or [sys.executable, "-m", "overplot.cli"]), *args],
                stdout=subprocess.PIPE, stderr=stderr, stdin=subprocess.DEVNULL, text=True,
                env=env,
            )  # fmt: skip
        self._queue: queue.Queue[str] = queue.Queue()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        assert self.process.stdout is not None
        for line in self.process.stdout:
            self.lines.append(line.rstrip("\n"))
            self._queue.put(line.rstrip("\n"))

    def wait_line(self, pattern: str, *, timeout_s: float) -> re.Match[str]:
        deadline = time.monotonic() + timeout_s
        while (left := deadline - time.monotonic()) > 0:
            try:
                line = self._queue.get(timeout=left)
            except queue.Empty:
                break
            if found := re.search(pattern, line):
                return found
        raise AssertionError(f"no line {pattern!r} in {timeout_s} s:\n{self.log.read_text()}")

    def stop(self, timeout_s: float = 15.0, *, how: int = signal.SIGINT) -> int:
        if self.process.poll() is None:
            self.process.send_signal(how)
            try:
                self.process.wait(timeout_s)
            except subprocess.TimeoutExpired:
                self.process.kill()
        code = self.process.wait(timeout_s)
        self._reader.join(timeout_s)
        if self.process.stdout is not None and not self._reader.is_alive():
            self.process.stdout.close()
        return code


def start_nats(folder: Path, port: int | None = None) -> tuple[str, Process]:
    """nats-server with JetStream stored in ``folder``, on ``port`` (else a free loopback
    port), ready; started again on the same port and folder, it keeps its streams."""
    port = port or free_port()
    server = Process(["-a", "127.0.0.1", "-p", str(port), "-js", "-sd", str(folder)],
                     folder / "nats.log", command=[NATS_SERVER])  # fmt: skip

    def answers() -> bool:
        with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), 0.5):
            return True
        return False

    until(answers, timeout_s=10, say="nats-server answers")
    return f"nats://127.0.0.1:{port}", server


def start_engine(bank: ModelBank, url: str, folder: Path, *extra: str) -> tuple[Process, int]:
    engine = Process(
        ["engine", "--bus", url, "--udp", "0", "--models", str(bank.folder), "--token", TOKEN,
         "--testpoint", TESTPOINT, "--reports", str(folder / "reports"), *extra],
        folder / "engine.stderr",
    )  # fmt: skip
    port = int(
        engine.wait_line(r"^telemetry udp: listening on 127\.0\.0\.1:(\d+)$", timeout_s=60)[1]
    )
    return engine, port


def start_display(url: str, stream: str, log: Path) -> tuple[Process, str]:
    display = Process(["serve", "--bus", url, "--stream", stream, "--port", "0"], log)
    address = display.wait_line(r"^overplot display: (http://127\.0\.0\.1:\d+/) ", timeout_s=60)[1]
    return display, address


def sim(port: int, log: Path, *extra: str, script: str = "x29-fig6") -> Process:
    """``script`` (x29-fig6: 22 s, trimmed and quiet until 5 s) streamed in real time to
    ``port``."""
    return Process(["sim", "--script", script, "--udp", f"127.0.0.1:{port}", *extra], log)


def get(url: str, path: str, token: str | None = None) -> tuple[int, dict[str, Any]]:
    return _call(urllib.request.Request(url + path, headers=_headers(token)))


def post(url: str, path: str, token: str | None = None) -> tuple[int, dict[str, Any]]:
    headers = {"Content-Type": "application/json", **_headers(token)}
    return _call(urllib.request.Request(url + path, data=b"{}", method="POST", headers=headers))


def _headers(token: str | None) -> dict[str, str]:
    return {} if token is None else {"X-Operator-Token": token}


def _call(request: urllib.request.Request) -> tuple[int, dict[str, Any]]:
    try:
        with urllib.request.urlopen(request, timeout=10) as answer:
            return answer.status, dict(json.loads(answer.read()))
    except urllib.error.HTTPError as refused:
        return refused.code, dict(json.loads(refused.read()))


def status(url: str) -> dict[str, Any]:
    code, body = get(url, "api/status")
    assert code == 200, body
    return body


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


def stream_of(bank: ModelBank) -> str:
    """The engine's default stream name: the test point's aircraft, else ``demo``."""
    aircraft = {e["testpoint"]: e.get("aircraft") for e in bank.entries}[TESTPOINT]
    return str(aircraft or "demo")
