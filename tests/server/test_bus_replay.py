"""``overplot replay --bus URL --stream NAME --since TIME`` (issue 17, point 4), with the real
processes: a real ``nats-server``, one ``overplot engine`` fed by ``overplot sim`` over UDP and
recording locally, then ``overplot replay --bus`` of the stream the engine left on the bus.

The bus's path (the engine's ``raw`` datagrams, read back by ``bus/replay.py``) is judged
against an independent one: the engine's own recording (Arrow, float64), written out here as a
Parquet file with pyarrow and replayed as a file. Both must give the same frames, and so the
same maneuvers, metrics and verdicts. The time forms of ``--since`` are checked against their
closed forms.
"""

from __future__ import annotations

import contextlib
import json
import time
from collections.abc import Iterator
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from bus_helpers import TESTPOINT, recording_engine, sim
from overplot.bank.bank import ModelBank
from overplot.cli.replay import parse_when
from overplot.record import read_recording
from overplot_command import overplot

NOW = datetime(2026, 12, 17, 10, 30, 0, tzinfo=UTC)
SCRIPT = "x29-fig7"  # 12 s in real time, a maneuver in it: the shortest flight that has one


@pytest.mark.parametrize(
    ("text", "back_s"), [("-90s", 90), ("-10m", 600), ("-2h", 7200), ("-1d", 86400), ("-1.5m", 90)]
)
def test_a_time_back_from_now(text: str, back_s: float) -> None:
    assert parse_when(text, now=NOW) == NOW - timedelta(seconds=back_s)


def test_an_iso_time_is_utc_unless_it_gives_an_offset() -> None:
    assert parse_when("2026-12-17T10:30:00") == NOW
    assert parse_when("2026-12-17T11:30:00+01:00") == NOW
    assert parse_when("2026-12-17T11:30:00+01:00").tzinfo == UTC
    assert parse_when("2026-12-17T10:30:00+00:00").utcoffset() == UTC.utcoffset(None)


@pytest.mark.parametrize("text", ["10m", "-10x", "yesterday", ""])
def test_other_times_are_refused_naming_the_forms(text: str) -> None:
    with pytest.raises(ValueError, match="ISO 8601"):
        parse_when(text)


@pytest.fixture(scope="module")
def session(bank: ModelBank, tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, Any]]:
    """A flight flown through the engine onto the bus and into its recording; the bus kept
    running after the engine stopped, holding the stream."""
    folder = tmp_path_factory.mktemp("bus-replay")
    with contextlib.ExitStack() as stack:
        url, engine, port = recording_engine(stack, bank, folder)
        started = datetime.now(UTC)
        flying = sim(port, folder / "sim.stderr", "--out", str(folder / "sent.csv"),
                     script=SCRIPT)  # fmt: skip
        stack.callback(flying.stop)
        assert flying.process.wait(90) == 0
        ended = datetime.now(UTC)
        time.sleep(1.5)  # the last datagrams reach the engine and the bus
        assert engine.stop() == 0
        (recording,) = [p for p in (folder / "rec").iterdir() if p.is_dir()]
        yield {
            "url": url,
            "folder": folder,
            "recording": recording,
            "started": started,
            "ended": ended,
        }


def _metrics(path: Path) -> dict[str, Any]:
    metrics: dict[str, Any] = json.loads(path.read_text())
    return metrics


def test_the_bus_replays_the_session_as_the_recording_does(
    bank: ModelBank, session: dict[str, Any], stream: str
) -> None:
    folder: Path = session["folder"]
    columns = read_recording(session["recording"]).frames
    table = pa.table({name: columns[name] for name in columns if name != "seq"})
    pq.write_table(table, folder / "recorded.parquet")
    common = ("--models", str(bank.folder), "--testpoint", TESTPOINT)
    from_file = overplot("replay", str(folder / "recorded.parquet"), *common,
                         "--metrics-json", str(folder / "file.json"), timeout_s=180)  # fmt: skip
    assert from_file.returncode == 0, from_file.stderr
    from_bus = overplot("replay", "--bus", session["url"], "--stream", stream, "--since", "-10m",
                        *common, "--metrics-json", str(folder / "bus.json"), timeout_s=180)  # fmt: skip
    assert from_bus.returncode == 0, from_bus.stderr
    file, bus = _metrics(folder / "file.json"), _metrics(folder / "bus.json")
    sent = (folder / "sent.csv").read_text().splitlines()[1:]
    # every frame the simulator sent, the engine recorded and the bus carried, none rejected
    assert bus["input"] == {"frames_read": len(sent), "rejected": {}}
    assert file["input"]["frames_read"] == len(sent)
    assert bus["maneuvers"] and [m["number"] for m in bus["maneuvers"]] == [
        m["number"] for m in file["maneuvers"]
    ]
    assert {k: v for k, v in bus.items() if k != "input"} == {
        k: v for k, v in file.items() if k != "input"
    }
    # the same table, but for the line naming what was read
    assert from_bus.stdout == from_file.stdout


def test_since_and_until_choose_the_range(
    bank: ModelBank, session: dict[str, Any], stream: str
) -> None:
    common = ("--bus", session["url"], "--stream", stream, "--models", str(bank.folder),
              "--testpoint", TESTPOINT)  # fmt: skip
    before = (session["started"] - timedelta(seconds=30)).isoformat()
    empty = overplot("replay", *common, "--since", "-1h", "--until", before, timeout_s=120)
    assert empty.returncode == 1 and empty.stdout == ""
    (line,) = empty.stderr.strip().splitlines()
    assert line.startswith("overplot: ") and "no telemetry frame in the stream there" in line
    # the last 10 s of the flight only: fewer frames, all of them later than the range's start
    since = session["ended"] - timedelta(seconds=10.0)
    folder: Path = session["folder"]
    late = overplot("replay", *common, "--since", since.isoformat(), "--metrics-json",
                    str(folder / "late.json"), timeout_s=120)  # fmt: skip
    assert late.returncode == 0, late.stderr
    read = _metrics(folder / "late.json")["input"]["frames_read"]
    sent = len((folder / "sent.csv").read_text().splitlines()) - 1
    assert 0 < read < sent


def test_the_bus_refuses_a_stream_it_does_not_hold(
    bank: ModelBank, session: dict[str, Any]
) -> None:
    run = overplot("replay", "--bus", session["url"], "--stream", "nosuch", "--models",
                   str(bank.folder), "--testpoint", TESTPOINT, timeout_s=120)  # fmt: skip
    assert run.returncode == 1
    assert "holds no stream nosuch (OVERPLOT_NOSUCH)" in run.stderr


def test_replay_takes_a_file_or_the_bus(bank: ModelBank, tmp_path: Path) -> None:
    common = ("--models", str(bank.folder), "--testpoint", TESTPOINT)
    none = overplot("replay", *common, timeout_s=60)
    assert none.returncode == 1 and "replay needs a FILE, or --bus URL --stream NAME" in none.stderr
    alone = overplot("replay", str(tmp_path / "x.csv"), "--since", "-1m", *common, timeout_s=60)
    assert alone.returncode == 1 and "--stream, --since and --until go with --bus" in alone.stderr
