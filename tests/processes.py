"""The tests' real processes, written once: an ``overplot`` command (this Python's ``-m
overplot.cli``) or another program (nats-server) in a subprocess of its own, its stderr in a
log file, its stdout lines read by a thread so that waiting for one is bounded; stopped as a
user stops it (Ctrl-C), killed when it does not stop in time. And the waits and HTTP calls
the tests make of a running ``overplot serve`` (``/api/status``), each bounded in time.
"""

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

OVERPLOT = [sys.executable, "-m", "overplot.cli"]
# what ``overplot serve`` prints once it listens: its page's address, each receiver's port
DISPLAY_LINE = r"^overplot display: (http://127\.0\.0\.1:\d+/) "
READER_JOIN_S = 5.0  # how long a stopped process's last stdout lines may take to be read


def listening_line(receiver: str) -> str:
    """The line of a receiver (``udp``, ``ch10-udp``) listening; its port the first group."""
    return rf"^telemetry {re.escape(receiver)}: listening on 127\.0\.0\.1:(\d+)$"


def free_port(kind: int = socket.SOCK_STREAM) -> int:
    """A loopback port free a moment ago (TCP, or UDP with ``socket.SOCK_DGRAM``)."""
    with socket.socket(socket.AF_INET, kind) as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def until(what: Callable[[], Any], *, timeout_s: float, say: str, poll_s: float = 0.05) -> Any:
    """``what()``'s first true answer, polled every ``poll_s`` until ``timeout_s``; a server
    not listening yet (an ``OSError``) is a false answer."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        with contextlib.suppress(OSError):
            if got := what():
                return got
        time.sleep(poll_s)
    raise AssertionError(f"{say} within {timeout_s} s")


class Process:
    """A command in a subprocess: ``args`` after ``command`` (default ``overplot``), stderr
    into ``log``, stdout lines kept in ``lines`` (all of them, as they come) and offered in
    order to ``wait_line``. The operator token of the caller's environment is not passed on:
    a test gives its own with ``--token`` or ``env``."""

    def __init__(
        self,
        args: list[str],
        log: Path,
        *,
        command: list[str] | None = None,
        env: dict[str, str] | None = None,
        name: str | None = None,
    ) -> None:
        full_env = {**os.environ, "PYTHONUNBUFFERED": "1"}
        full_env.pop("OVERPLOT_OPERATOR_TOKEN", None)
        self.name = name or log.stem
        self.log = log
        self.lines: list[str] = []
        with log.open("wb") as stderr:
            self.process = subprocess.Popen(
                [*(command or OVERPLOT), *args],
                stdout=subprocess.PIPE, stderr=stderr, stdin=subprocess.DEVNULL, text=True,
                env={**full_env, **(env or {})},
            )  # fmt: skip
        self._queue: queue.Queue[str | None] = queue.Queue()  # None: stdout closed
        self._ended = False
        self._reader = threading.Thread(target=self._read, name=f"{self.name}-out", daemon=True)
        self._reader.start()

    def _read(self) -> None:
        assert self.process.stdout is not None
        for line in self.process.stdout:
            self.lines.append(line.rstrip("\n"))
            self._queue.put(line.rstrip("\n"))
        self._queue.put(None)

    def stderr(self) -> str:
        return self.log.read_text(errors="replace")

    def wait_line(self, pattern: str, *, timeout_s: float) -> re.Match[str]:
        """The first stdout line (after those earlier waits took) that ``pattern`` matches;
        an AssertionError with the log when none comes in ``timeout_s`` or the process ends
        (its stdout closed) before one."""
        deadline = time.monotonic() + timeout_s
        while not self._ended and (left := deadline - time.monotonic()) > 0:
            try:
                line = self._queue.get(timeout=left)
            except queue.Empty:
                break
            if line is None:
                self._ended = True
            elif found := re.search(pattern, line):
                return found
        why = "ended before printing" if self._ended else f"printed in {timeout_s} s no line"
        raise AssertionError(f"{self.name} {why} {pattern!r}; stderr:\n{self.stderr()}")

    def wait(self, timeout_s: float) -> int:
        """Its exit status, once it has ended by itself (bounded)."""
        return self.process.wait(timeout_s)

    def stop(self, timeout_s: float = 15.0, *, how: int = signal.SIGINT) -> int:
        """Ctrl-C (or ``how``), as a user stops it; killed if it has not stopped in
        ``timeout_s``. Its exit status; stopping it again returns the same."""
        if self.process.poll() is None:
            self.process.send_signal(how)
            try:
                self.process.wait(timeout_s)
            except subprocess.TimeoutExpired:
                self.process.kill()
        code = self.process.wait(timeout_s)
        self._reader.join(READER_JOIN_S)  # a child it started may hold its stdout open
        if self.process.stdout is not None and not self._reader.is_alive():
            self.process.stdout.close()
        return code


def serve(args: list[str], log: Path, *, receiver: str | None = None) -> tuple[Process, str, int]:
    """``overplot serve ARGS`` (``--port 0`` among them), once it listens: the process, its
    page's address and, with ``receiver``, that receiver's port (else 0)."""
    process = Process(["serve", *args], log)
    try:
        url = process.wait_line(DISPLAY_LINE, timeout_s=60)[1]
        port = 0 if receiver is None else int(
            process.wait_line(listening_line(receiver), timeout_s=10)[1]
        )  # fmt: skip
    except BaseException:
        process.stop()
        raise
    return process, url, port


def get(url: str, path: str, token: str | None = None) -> tuple[int, dict[str, Any]]:
    """GET ``url + path``: the status code and the JSON answer (refusals too)."""
    return _call(urllib.request.Request(url + path, headers=_headers(token)))


def post(
    url: str, path: str, token: str | None = None, body: dict[str, Any] | None = None
) -> tuple[int, dict[str, Any]]:
    """POST ``body`` (default ``{}``) as JSON to ``url + path``, as the operator with
    ``token``: the status code and the JSON answer (refusals too)."""
    headers = {"Content-Type": "application/json", **_headers(token)}
    data = json.dumps(body or {}).encode()
    return _call(urllib.request.Request(url + path, data=data, method="POST", headers=headers))


def status(url: str) -> dict[str, Any]:
    """``/api/status`` of the display at ``url``."""
    code, body = get(url, "api/status")
    assert code == 200, body
    return body


def _headers(token: str | None) -> dict[str, str]:
    return {} if token is None else {"X-Operator-Token": token}


def _call(request: urllib.request.Request) -> tuple[int, dict[str, Any]]:
    try:
        with urllib.request.urlopen(request, timeout=10) as answer:
            return answer.status, dict(json.loads(answer.read()))
    except urllib.error.HTTPError as refused:
        return refused.code, dict(json.loads(refused.read()))


def children(pid: int) -> list[int]:
    """The live processes whose parent is ``pid`` (Linux: each process's ``/proc/N/stat``)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit() and (stat := _stat(int(entry.name))) is not None:
            state, ppid = stat
            if ppid == pid and state != "Z":
                found.append(int(entry.name))
    return found


def alive(pid: int) -> bool:
    """``pid`` runs (a zombie, ended but not yet reaped, does not)."""
    stat = _stat(pid)
    return stat is not None and stat[0] != "Z"


def _stat(pid: int) -> tuple[str, int] | None:
    """``pid``'s state letter and parent, or None when it is gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text.rsplit(")", 1)[1].split()  # after the name, which may hold spaces
    return fields[0], int(fields[1])
