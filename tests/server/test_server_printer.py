"""The printer: a maneuver's quick look and hard copy, in process and through its own process;
a hard copy appears only whole, under its own name."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest

from overplot.bank.bank import ModelBank
from overplot.compare.replay import Engine, ManeuverResult, make_session
from overplot.report import ManeuverRecord, from_result, quick_look, quick_look_lines, verdicts
from overplot.server.printer import Printer, print_maneuver
from overplot.telemetry.frame import Frame

TESTPOINT = "DEMO-TP1-600FPS-H10K"


@pytest.fixture(scope="module")
def record(bank: ModelBank, flight_frames: list[Frame]) -> ManeuverRecord:
    """The first maneuver of the flown script (a pitch doublet), as a hard copy shows it."""
    ended: list[ManeuverResult] = []
    engine = Engine(make_session(bank.cards(TESTPOINT)), on_maneuver=ended.append, keep_all=False)
    for frame in flight_frames[:40]:
        engine.feed(frame)
    engine.initialize()
    for frame in flight_frames[40:]:
        engine.feed(frame)
        if ended:
            break
    assert ended and ended[0].paired
    return from_result(ended[0])


def test_the_quick_look_is_the_maneuver_s(record: ManeuverRecord, tmp_path: Path) -> None:
    path, look = print_maneuver(record, None)
    message = json.loads(look)
    assert path is None and list(tmp_path.iterdir()) == []
    assert message == {
        "type": "quicklook",
        "maneuver": record.number,
        "lines": quick_look_lines(record),
        "verdicts": verdicts(record),
        **json.loads(json.dumps(quick_look(record).as_message())),  # the data the page draws
    }
    assert {m["source"] for m in message["modes"]} == {"flight", *record.predicted}
    # Every compared channel has its verdict on the linear prediction, as its score says.
    assert [v["channel"] for v in message["verdicts"]] == record.compared
    for v in message["verdicts"]:
        assert v["verdict"] == record.metrics["linear"][v["channel"]].verdict


def test_a_hard_copy_is_renamed_into_place_when_whole(
    record: ManeuverRecord, tmp_path: Path
) -> None:
    target = tmp_path / "maneuver.pdf"
    path, _ = print_maneuver(record, target)
    assert path == target and target.read_bytes().startswith(b"%PDF")
    assert [p.name for p in tmp_path.iterdir()] == ["maneuver.pdf"]  # no partial file left


def test_a_hard_copy_that_fails_leaves_no_partial_file(
    record: ManeuverRecord, tmp_path: Path
) -> None:
    channel = next(iter(record.flight))
    broken = replace(record, flight={**record.flight, channel: record.flight[channel][:-1]})
    target = tmp_path / "maneuver.pdf"
    with pytest.raises(ValueError):  # a trace one sample short cannot be drawn
        print_maneuver(broken, target)
    assert list(tmp_path.iterdir()) == []


def test_the_printer_process_hands_each_quick_look_on_once(
    record: ManeuverRecord, tmp_path: Path
) -> None:
    printer = Printer()
    try:
        job = printer.submit(record, tmp_path / "maneuver.pdf")
        assert printer.jobs == [job]
        path, look = job.result(timeout=120)
        assert path == tmp_path / "maneuver.pdf" and path.is_file()
        assert printer.quick_looks() == [look]
        assert printer.quick_looks() == []  # handed on once
    finally:
        printer.shutdown()
