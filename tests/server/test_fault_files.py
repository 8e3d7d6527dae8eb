"""The files of a day of flying, against the real processes (issue 14, items 3 and 6):

- ``overplot serve`` with ``overplot sim`` streaming into it, two sessions of the same test
  point (select, initialize, a maneuver; select again, initialize, a maneuver): both hard
  copies and both recordings exist under names of their own, the first untouched;
- ``overplot demo --headless`` killed while it prints a hard copy: no file under a final
  ``.pdf`` name is anything but a whole PDF (pdfinfo reads it).

Every process binds 127.0.0.1 on a port the system chooses, every wait is bounded, and every
process started here is stopped on the way out.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import signal
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from overplot.bank.bank import ModelBank

TESTPOINT = "DEMO-TP1-600FPS-H10K"
TOKEN = "fault-files-operator-token"


def start(args: list[str], log: Path) -> subprocess.Popen[str]:
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    env.pop("OVERPLOT_OPERATOR_TOKEN", None)
    with log.open("w") as stderr:
        return subprocess.Popen(
            [sys.executable, "-m", "overplot.cli", *args],
            stdout=subprocess.PIPE,
            stderr=stderr,
            stdin=subprocess.DEVNULL,
            text=True,
            env=env,
        )


def stop(process: subprocess.Popen[str]) -> None:
    """Ctrl-C, as a user stops it; killed when it does not stop in 15 s."""
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(15)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(15)
    if process.stdout is not None:
        process.stdout.close()


def wait_for(what: str, check: Callable[[], Any], *, timeout_s: float) -> Any:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if found := check():
            return found
        time.sleep(0.1)
    raise AssertionError(f"no {what} in {timeout_s} s")


def whole_pdf(path: Path) -> bool:
    info = subprocess.run(["pdfinfo", str(path)], capture_output=True, text=True, timeout=30)
    return info.returncode == 0 and "Pages:" in info.stdout


def pdftotext(path: Path) -> str:
    return subprocess.run(
        ["pdftotext", "-layout", str(path), "-"], capture_output=True, text=True, check=True
    ).stdout


class Serve:
    """``overplot serve`` on free ports, recording and printing into ``tmp``."""

    def __init__(self, bank: ModelBank, tmp: Path) -> None:
        self.reports = tmp / "reports"
        self.recordings = tmp / "recordings"
        self.tmp = tmp
        self.process = start(
            ["serve", "--models", str(bank.folder), "--udp", "0", "--port", "0",
             "--token", TOKEN, "--testpoint", TESTPOINT, "--reports", str(self.reports),
             "--record", str(self.recordings)],
            tmp / "serve.stderr",
        )  # fmt: skip
        assert self.process.stdout is not None
        self.url = self.port = ""
        deadline = time.monotonic() + 60
        for line in self.process.stdout:  # bounded: serve prints both within seconds
            if found := re.search(r"^overplot display: (http://127\.0\.0\.1:\d+/) ", line):
                self.url = found[1]
            if found := re.search(r"^telemetry udp: listening on 127\.0\.0\.1:(\d+)$", line):
                self.port = found[1]
            if (self.url and self.port) or time.monotonic() > deadline:
                break
        assert self.url and self.port, (tmp / "serve.stderr").read_text()

    def post(self, path: str, body: dict[str, Any]) -> int:
        request = urllib.request.Request(
            self.url + path,
            data=json.dumps(body).encode(),
            headers={"Content-Type": "application/json", "X-Operator-Token": TOKEN},
            method="POST",
        )
        try:
            with urllib.request.urlopen(request, timeout=10) as answer:
                return int(answer.status)
        except urllib.error.HTTPError as refused:
            return int(refused.code)

    def status(self) -> dict[str, Any]:
        with urllib.request.urlopen(self.url + "api/status", timeout=10) as answer:
            document: dict[str, Any] = json.loads(answer.read())
            return document

    def reports_listed(self) -> list[str]:
        with urllib.request.urlopen(self.url + "api/reports", timeout=10) as answer:
            return [r["name"] for r in json.loads(answer.read())["reports"]]

    def fly(self, name: str) -> subprocess.Popen[str]:
        return start(
            ["sim", "--script", "x29-fig6", "--udp", f"127.0.0.1:{self.port}"],
            self.tmp / f"{name}.stderr",
        )

    def initialize(self) -> None:
        """Initialize once the session has a trim window of frames (409 until then)."""
        wait_for("initialize", lambda: self.post("api/initialize", {}) == 200, timeout_s=15)


@pytest.fixture
def serve(bank: ModelBank, tmp_path: Path) -> Iterator[Serve]:
    server = Serve(bank, tmp_path)
    try:
        yield server
    finally:
        stop(server.process)


def maneuver_one(serve: Serve) -> Callable[[], list[str]]:
    return lambda: [n for n in serve.reports_listed() if n.endswith("-maneuver-001.pdf")]


def test_two_sessions_of_one_test_point_keep_both_hard_copies(serve: Serve) -> None:
    """One flight, x29-fig6: session 1 initializes in the quiet start and sees the doublets
    (5 to 17 s); the test point is selected again once they end and session 2, initialized
    at once, sees the rap (18 s): each session's first maneuver, both ``maneuver-001``."""
    with contextlib.ExitStack() as flights:
        flight = serve.fly("sim")
        flights.callback(stop, flight)
        time.sleep(1.5)  # the quiet start: the trim
        serve.initialize()
        wait_for(
            "the end of the doublets",
            lambda: serve.status()["maneuver"] == {"number": 1, "state": "armed", "count": 1},
            timeout_s=40,
        )
        assert serve.post("api/testpoint", {"name": TESTPOINT}) == 200
        serve.initialize()
        assert serve.status()["t_init"] < 18.0  # before the rap
        both = wait_for(
            "both sessions' hard copies",
            lambda: len(found := maneuver_one(serve)()) == 2 and found,
            timeout_s=120,
        )
        flight.wait(30)  # the flight is over (22 s)

    assert len(set(both)) == 2, both
    sessions = sorted(p.name for p in serve.recordings.iterdir())
    assert len(sessions) == 2
    assert {n.removesuffix("-maneuver-001.pdf") for n in both} == set(sessions)
    first = serve.reports / f"{sessions[0]}-maneuver-001.pdf"
    assert "maneuver 1, 5.00" in pdftotext(first)  # the doublets: not replaced by the rap
    assert "maneuver 1, 18.00" in pdftotext(serve.reports / f"{sessions[1]}-maneuver-001.pdf")
    pdfs = sorted(serve.reports.glob("*.pdf"))
    assert len(pdfs) == 2 and all(whole_pdf(p) for p in pdfs)


def test_demo_killed_while_printing_leaves_no_broken_pdf(tmp_path: Path) -> None:
    out = tmp_path / "demo"
    out.mkdir()
    demo = start(["demo", "--headless", "--duration", "36", "--out", str(out)], tmp_path / "e")
    try:
        # Killed the moment the second hard copy is being written, whatever its name then.
        printing = wait_for(
            "second hard copy being written",
            lambda: [p for p in out.iterdir() if "maneuver-002" in p.name],
            timeout_s=180,
        )
        demo.send_signal(signal.SIGKILL)
        demo.wait(15)
    finally:
        stop(demo)
    pdfs = [p for p in out.iterdir() if p.name.endswith(".pdf")]
    assert pdfs, printing  # the first hard copy was complete
    broken = [p.name for p in pdfs if not whole_pdf(p)]
    assert broken == [], f"killed while printing {printing}: {broken} are not whole PDFs"
