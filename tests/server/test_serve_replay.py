"""``overplot serve --replay FILE --map M``: a ground station's file, under its own names,
played as the server's telemetry, against the real process on 127.0.0.1 (a free port, every
wait bounded, the process stopped on the way out)."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from foreign_names import rename
from overplot.bank.bank import ModelBank
from overplot_command import overplot
from processes import Process, post, status, until
from processes import serve as start_serve

TESTPOINT = "DEMO-TP1-600FPS-H10K"
TOKEN = "serve-replay-operator-token"


@pytest.fixture(scope="module")
def station_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """x29-fig7 (a roll pulse at 2.5 s) under the station's names, with its map."""
    folder = tmp_path_factory.mktemp("station")
    run = overplot("sim", "--script", "x29-fig7", "--out", "run.csv", "--fast", cwd=folder)
    assert run.returncode == 0, run.stderr
    rename(folder / "run.csv", folder / "station.csv", folder / "station.toml")
    return folder


@dataclass(frozen=True)
class Serve:
    process: Process
    url: str

    def status(self) -> dict[str, Any]:
        return status(self.url)

    def initialize(self) -> int:
        return post(self.url, "api/initialize", TOKEN)[0]


@pytest.fixture
def serve(bank: ModelBank, station_file: Path, tmp_path: Path) -> Iterator[Serve]:
    process, url, _ = start_serve(
        ["--models", str(bank.folder), "--port", "0", "--token", TOKEN, "--testpoint", TESTPOINT,
         "--reports", str(tmp_path / "reports"), "--replay", str(station_file / "station.csv"),
         "--map", str(station_file / "station.toml"), "--speed", "0.5"],
        tmp_path / "serve.stderr",
    )  # fmt: skip
    try:
        yield Serve(process, url)
    finally:
        process.stop()


def test_a_mapped_file_replayed_through_serve_is_a_live_stream(serve: Serve) -> None:
    """At half speed the quiet trim before the pulse (2.5 s) lasts 5 s: initialized in it,
    the session counts the file's frames and sees its maneuvers; when the file ends (480
    frames) the server keeps serving."""
    until(lambda: serve.initialize() == 200, timeout_s=15, say="initialize")
    assert serve.status()["t_init"] < 2.5
    until(lambda: serve.status()["maneuver"]["count"] >= 1, timeout_s=60, say="a maneuver")

    def ended() -> dict[str, Any] | None:
        sources = serve.status()["telemetry"]["sources"]
        return next((s for s in sources if s["name"] == "replay"
                     and s["counters"].get("frames") == 480), None)  # fmt: skip

    replay = until(ended, timeout_s=60, say="the file's end")
    assert replay["address"].endswith("station.csv")
    status = serve.status()
    assert status["engine"]["frames"] > 400 and status["maneuver"]["count"] >= 1
    assert serve.process.process.poll() is None  # the file has ended, the display serves on


def test_a_bad_map_is_one_line(bank: ModelBank, station_file: Path, tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text('[parameters.GS_ALPHA_DEG]\nchannel = "alpha_deg"\nfrom_unit = "furlong"\n')
    run = overplot("serve", "--models", str(bank.folder), "--port", "0", "--replay",
                   str(station_file / "station.csv"), "--map", str(bad), timeout_s=60)  # fmt: skip
    assert run.returncode == 1 and run.stdout == ""
    (line,) = run.stderr.strip().splitlines()
    assert "bad.toml:3: parameter 'GS_ALPHA_DEG': unknown unit 'furlong'" in line
