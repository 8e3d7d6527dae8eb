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
import signal
import subprocess
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from overplot.bank.bank import ModelBank
from processes import Process, get, post, status, until
from processes import serve as start_serve

TESTPOINT = "DEMO-TP1-600FPS-H10K"
TOKEN = "fault-files-operator-token"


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
        self.process, self.url, self.port = start_serve(
            ["--models", str(bank.folder), "--udp", "0", "--port", "0",
             "--token", TOKEN, "--testpoint", TESTPOINT, "--reports", str(self.reports),
             "--record", str(self.recordings)],
            tmp / "serve.stderr", receiver="udp",
        )  # fmt: skip

    def post(self, path: str, body: dict[str, Any]) -> int:
        return post(self.url, path, TOKEN, body)[0]

    def status(self) -> dict[str, Any]:
        return status(self.url)

    def reports_listed(self) -> list[str]:
        code, body = get(self.url, "api/reports")
        assert code == 200, body
        return [r["name"] for r in body["reports"]]

    def fly(self, name: str) -> Process:
        return Process(
            ["sim", "--script", "x29-fig6", "--udp", f"127.0.0.1:{self.port}"],
            self.tmp / f"{name}.stderr",
        )

    def initialize(self) -> None:
        """Initialize once the session has a trim window of frames (409 until then)."""
        until(lambda: self.post("api/initialize", {}) == 200, timeout_s=15, say="initialize")


@pytest.fixture
def serve(bank: ModelBank, tmp_path: Path) -> Iterator[Serve]:
    server = Serve(bank, tmp_path)
    try:
        yield server
    finally:
        server.process.stop()


def maneuver_one(serve: Serve) -> Callable[[], list[str]]:
    return lambda: [n for n in serve.reports_listed() if n.endswith("-maneuver-001.pdf")]


def test_two_sessions_of_one_test_point_keep_both_hard_copies(serve: Serve) -> None:
    """One flight, x29-fig6: session 1 initializes in the quiet start and sees the doublets
    (5 to 17 s); the test point is selected again once they end and session 2, initialized
    at once, sees the rap (18 s): each session's first maneuver, both ``maneuver-001``."""
    with contextlib.ExitStack() as flights:
        flight = serve.fly("sim")
        flights.callback(flight.stop)
        time.sleep(1.5)  # the quiet start: the trim
        serve.initialize()
        until(
            lambda: serve.status()["maneuver"] == {"number": 1, "state": "armed", "count": 1},
            timeout_s=40, say="the end of the doublets",
        )  # fmt: skip
        assert serve.post("api/testpoint", {"name": TESTPOINT}) == 200
        serve.initialize()
        assert serve.status()["t_init"] < 18.0  # before the rap
        both = until(
            lambda: len(found := maneuver_one(serve)()) == 2 and found,
            timeout_s=120, say="both sessions' hard copies",
        )  # fmt: skip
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
    demo = Process(["demo", "--headless", "--duration", "36", "--out", str(out)], tmp_path / "e")
    try:
        # Killed the moment the second hard copy is being written, whatever its name then.
        printing = until(
            lambda: [p for p in out.iterdir() if "maneuver-002" in p.name],
            timeout_s=180, say="second hard copy being written",
        )  # fmt: skip
        demo.stop(how=signal.SIGKILL)
    finally:
        demo.stop()
    pdfs = [p for p in out.iterdir() if p.name.endswith(".pdf")]
    assert pdfs, printing  # the first hard copy was complete
    broken = [p.name for p in pdfs if not whole_pdf(p)]
    assert broken == [], f"killed while printing {printing}: {broken} are not whole PDFs"
