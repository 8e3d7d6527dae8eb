"""Faults of a maneuver's life against the real commands (issue 14, items 2 and 4): ``overplot
serve`` and ``overplot sim`` in subprocesses of their own, over loopback UDP.

- An initialize through the API while the simulator's maneuver is active: the maneuver is
  halted by it, printed (its hard copy in ``/api/reports``) and kept in the recording's log
  before the new initialize.
- A pedal held longer than ``--max-maneuver-s``: the maneuver is closed as ``too long``,
  printed, logged, and no other starts while the pedal stays held.

Every process binds 127.0.0.1 on a port free a moment before, is stopped (Ctrl-C, as a user
stops it; killed if it hangs) in the fixture's teardown, and every wait is bounded in time.
"""

from __future__ import annotations

import json
import time
import urllib.request
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from overplot.bank.bank import ModelBank
from overplot.compare.maneuver import INITIALIZE, TOO_LONG
from processes import Process, get, post, until
from processes import serve as start_serve

TESTPOINT = "DEMO-TP1-600FPS-H10K"
TOKEN = "fault-maneuver-operator-token"
MAX_MANEUVER_S = 3.0  # the held pedal of ``held-pedal`` lasts 12 s
STOP_S = 90.0  # serve prints the maneuver it holds as it stops


@dataclass
class Served:
    """A running ``overplot serve``, and how to start a simulator streaming into it."""

    url: str
    udp_port: int
    reports: Path
    recordings: Path
    processes: list[Process]
    logs: Path

    def sim(self, script: str) -> Process:
        sim = Process(["sim", "--script", script, "--udp", f"127.0.0.1:{self.udp_port}"],
                      self.logs / "sim.stderr")  # fmt: skip
        self.processes.append(sim)
        return sim

    def get(self, path: str) -> Any:
        code, body = get(self.url, path)
        assert code == 200, body
        return body

    def post(self, path: str) -> Any:
        code, body = post(self.url, path, TOKEN)
        assert code == 200, body
        return body

    def initialize_in_the_trimmed_start(self, before_s: float) -> float:
        """Initialize once a full trim window (0.5 s) has come; returns its source time."""
        until(lambda: self.get("api/status")["telemetry"]["frames_accepted"] >= 30,
              timeout_s=60, say="telemetry")  # fmt: skip
        t_init = float(self.post("api/initialize")["t_init"])
        assert t_init < before_s, f"initialized at {t_init} s, after the first input"
        return t_init

    def log(self) -> list[dict[str, Any]]:
        """The recording's log (after serve has stopped: every entry written and closed)."""
        (folder,) = self.recordings.iterdir()
        lines = (folder / "log.jsonl").read_text().splitlines()
        return [json.loads(line) for line in lines]


@pytest.fixture
def served(bank: ModelBank, tmp_path: Path) -> Iterator[Served]:
    reports, recordings = tmp_path / "reports", tmp_path / "rec"
    serve, url, udp = start_serve(
        ["--models", str(bank.folder), "--udp", "0", "--port", "0",
         "--token", TOKEN, "--testpoint", TESTPOINT, "--reports", str(reports),
         "--record", str(recordings), "--max-maneuver-s", str(MAX_MANEUVER_S)],
        tmp_path / "serve.stderr", receiver="udp",
    )  # fmt: skip
    run = Served(url, udp, reports, recordings, [serve], tmp_path)
    try:
        until(lambda: run.get("api/status")["testpoint"] == TESTPOINT, timeout_s=30,
              say="the test point selected")  # fmt: skip
        yield run
    finally:
        codes = [process.stop(STOP_S) for process in reversed(run.processes)]
    # stopped by Ctrl-C (130) or done; never a traceback
    assert codes[-1] in (0, 130) and "Traceback" not in serve.stderr(), serve.stderr()


def hard_copies(run: Served) -> list[dict[str, Any]]:
    return list(run.get("api/reports")["reports"])


def actions_and_maneuvers(log: list[dict[str, Any]]) -> list[tuple[str, Any]]:
    return [
        ("initialize", None) if e.get("action") == "initialize" else ("maneuver", e["number"])
        for e in log
        if e.get("action") == "initialize" or e["type"] == "maneuver"
    ]


def test_an_initialize_while_the_maneuver_is_active_prints_and_logs_it(served: Served) -> None:
    sim = served.sim("x29-fig6")  # trimmed until the first pitch doublet at 5 s
    served.initialize_in_the_trimmed_start(before_s=5.0)
    until(
        lambda: served.get("api/status")["maneuver"]["state"] == "active",
        timeout_s=30,
        say="active maneuver",
    )
    time.sleep(0.5)  # well into the doublet
    halted_at = float(served.post("api/initialize")["t_init"])
    assert 5.0 < halted_at < 7.0  # the first doublet (5.0-5.6 s) or just after it
    # the data stops near the next doublet (7 s); on a loaded machine the stop may come after
    # it, and that doublet is a maneuver of its own: what is asked of maneuver 1 holds either way
    sim.stop(STOP_S)

    def first_printed() -> list[dict[str, Any]]:
        return [c for c in hard_copies(served) if c["name"].endswith("-maneuver-001.pdf")]

    printed = until(first_printed, timeout_s=90, say="maneuver 1's hard copy")
    assert len(printed) == 1 and printed[0]["size_bytes"] > 10_000, printed
    with urllib.request.urlopen(served.url + printed[0]["url"].lstrip("/"), timeout=5) as pdf:
        assert pdf.read(5) == b"%PDF-"
    served.processes[0].stop(STOP_S)  # serve: the recording closed
    log = served.log()
    # maneuver 1 is logged as halted by the initialize, before that initialize
    assert actions_and_maneuvers(log)[:3] == [("initialize", None), ("maneuver", 1),
                                              ("initialize", None)]  # fmt: skip
    first = next(e for e in log if e["type"] == "maneuver")
    assert first["halted_by"] == INITIALIZE and first["t_end"] == pytest.approx(halted_at)
    assert first["metrics"]["linear"]["q_dps"]["frames"] > 0


def test_a_held_pedal_is_closed_as_too_long_and_printed(served: Served) -> None:
    sim = served.sim("held-pedal")  # the pedal held from 2 s to 14 s, then released
    served.initialize_in_the_trimmed_start(before_s=2.0)

    def closed() -> dict[str, Any] | None:
        maneuver = dict(served.get("api/status")["maneuver"])
        return maneuver if maneuver["count"] == 1 and maneuver["state"] == "armed" else None

    assert until(closed, timeout_s=30, say="maneuver closed")
    assert sim.process.poll() is None, "closed only after the pedal was released"
    assert sim.wait(60) == 0, sim.stderr()
    # the pedal stayed held for seconds after the close: no other maneuver started
    assert served.get("api/status")["maneuver"]["count"] == 1
    printed = until(lambda: hard_copies(served), timeout_s=90, say="hard copy")
    assert len(printed) == 1, printed
    served.processes[0].stop(STOP_S)  # serve: the recording closed
    maneuvers = [e for e in served.log() if e["type"] == "maneuver"]
    assert [m["halted_by"] for m in maneuvers] == [TOO_LONG], maneuvers
    assert maneuvers[0]["t_end"] - maneuvers[0]["t_start"] == pytest.approx(MAX_MANEUVER_S)
    assert 2.0 <= maneuvers[0]["t_start"] < 2.5  # the press
