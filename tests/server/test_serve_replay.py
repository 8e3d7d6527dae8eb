"""``overplot serve --replay FILE --map M``: a ground station's file, under its own names,
played as the server's telemetry, against the real process on 127.0.0.1 (a free port, every
wait bounded, the process stopped on the way out)."""

from __future__ import annotations

import json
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

from foreign_names import rename
from overplot.bank.bank import ModelBank
from overplot_command import overplot

TESTPOINT = "DEMO-TP1-600FPS-H10K"
TOKEN = "serve-replay-operator-token"


def wait_for(what: str, check: Callable[[], Any], *, timeout_s: float) -> Any:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if found := check():
            return found
        time.sleep(0.1)
    raise AssertionError(f"no {what} in {timeout_s} s")


@pytest.fixture(scope="module")
def station_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """x29-fig7 (a roll pulse at 2.5 s) under the station's names, with its map."""
    folder = tmp_path_factory.mktemp("station")
    run = overplot("sim", "--script", "x29-fig7", "--out", "run.csv", "--fast", cwd=folder)
    assert run.returncode == 0, run.stderr
    rename(folder / "run.csv", folder / "station.csv", folder / "station.toml")
    return folder


class Serve:
    def __init__(self, args: list[str], log: Path) -> None:
        with log.open("w") as stderr:
            self.process = subprocess.Popen(
                [sys.executable, "-m", "overplot.cli", "serve", *args],
                stdout=subprocess.PIPE, stderr=stderr, stdin=subprocess.DEVNULL, text=True,
            )  # fmt: skip
        assert self.process.stdout is not None
        self.url = ""
        deadline = time.monotonic() + 60
        for line in self.process.stdout:  # bounded: serve prints its address within seconds
            if found := re.search(r"^overplot display: (http://127\.0\.0\.1:\d+/) ", line):
                self.url = found[1]
            if self.url or time.monotonic() > deadline:
                break
        assert self.url, log.read_text()

    def status(self) -> dict[str, Any]:
        with urllib.request.urlopen(self.url + "api/status", timeout=10) as answer:
            document: dict[str, Any] = json.loads(answer.read())
            return document

    def initialize(self) -> int:
        request = urllib.request.Request(
            self.url + "api/initialize", data=b"{}", method="POST",
            headers={"Content-Type": "application/json", "X-Operator-Token": TOKEN},
        )  # fmt: skip
        try:
            with urllib.request.urlopen(request, timeout=10) as answer:
                return int(answer.status)
        except urllib.error.HTTPError as refused:
            return int(refused.code)

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(15)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(15)
        if self.process.stdout is not None:
            self.process.stdout.close()


@pytest.fixture
def serve(bank: ModelBank, station_file: Path, tmp_path: Path) -> Iterator[Serve]:
    server = Serve(
        ["--models", str(bank.folder), "--port", "0", "--token", TOKEN, "--testpoint", TESTPOINT,
         "--reports", str(tmp_path / "reports"), "--replay", str(station_file / "station.csv"),
         "--map", str(station_file / "station.toml"), "--speed", "0.5"],
        tmp_path / "serve.stderr",
    )  # fmt: skip
    try:
        yield server
    finally:
        server.stop()


def test_a_mapped_file_replayed_through_serve_is_a_live_stream(serve: Serve) -> None:
    """At half speed the quiet trim before the pulse (2.5 s) lasts 5 s: initialized in it,
    the session counts the file's frames and sees its maneuvers; when the file ends (480
    frames) the server keeps serving."""
    wait_for("initialize", lambda: serve.initialize() == 200, timeout_s=15)
    assert serve.status()["t_init"] < 2.5
    wait_for("a maneuver", lambda: serve.status()["maneuver"]["count"] >= 1, timeout_s=60)

    def ended() -> dict[str, Any] | None:
        sources = serve.status()["telemetry"]["sources"]
        return next((s for s in sources if s["name"] == "replay"
                     and s["counters"].get("frames") == 480), None)  # fmt: skip

    replay = wait_for("the file's end", ended, timeout_s=60)
    assert replay["address"].endswith("station.csv")
    status = serve.status()
    assert status["engine"]["frames"] > 400 and status["maneuver"]["count"] >= 1
    assert serve.process.poll() is None  # the file has ended, the display serves on


def test_a_bad_map_is_one_line(bank: ModelBank, station_file: Path, tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text('[parameters.GS_ALPHA_DEG]\nchannel = "alpha_deg"\nfrom_unit = "furlong"\n')
    run = overplot("serve", "--models", str(bank.folder), "--port", "0", "--replay",
                   str(station_file / "station.csv"), "--map", str(bad), timeout_s=60)  # fmt: skip
    assert run.returncode == 1 and run.stdout == ""
    (line,) = run.stderr.strip().splitlines()
    assert "bad.toml:3: parameter 'GS_ALPHA_DEG': unknown unit 'furlong'" in line
