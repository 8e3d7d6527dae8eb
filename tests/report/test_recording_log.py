"""The recording's log: every entry kind the recorder writes reads back as it was written, and
a line that is not an entry is one error naming the file and the line."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from pathlib import Path

import pytest

from overplot.compare.metrics import Agreement
from overplot.errors import RecordingError
from overplot.lti.card import ModelCard
from overplot.record import (
    Entry,
    EventEntry,
    HaltEntry,
    InitializeEntry,
    ManeuverEntry,
    MetaEntry,
    MetricsEntry,
    Recorder,
    Score,
    SessionEntry,
    read_recording,
)
from overplot.record.reader import read_log

META = MetaEntry(source="flight 12.csv", testpoint="TP-REPORT")


def entries(score: Callable[..., Score]) -> list[Entry]:
    return [
        InitializeEntry(t=2.5, window_s=0.5, trim={"q_dps": 0.25, "elevator_deg": -1.5}),
        EventEntry("rate_saturation", "elevator_deg", 3.0, 3.25, "rate limit 60 deg/s"),
        EventEntry("divergence", "q_dps", 3.5, None),
        ManeuverEntry(
            number=1,
            t_start=3.0,
            t_end=9.5,
            halted_by="quiet",
            metrics={"linear": {"q_dps": score(0.2, within=False)}, "nonlinear": {}},
        ),
        HaltEntry(maneuver=1),
        HaltEntry(maneuver=None),
        MetricsEntry({"testpoint": "TP-REPORT", "init_t": 2.5, "frames": 400}),
    ]


def write(folder: Path, *entries: Entry) -> Path:
    recorder = Recorder(folder, meta=META)
    for entry in entries:
        recorder.write(entry)
    recorder.close()
    return folder / "log.jsonl"


def test_every_entry_kind_reads_back_as_written(
    tmp_path: Path, card: ModelCard, score: Callable[..., Score]
) -> None:
    written = entries(score)
    session = SessionEntry("TP-REPORT", 0.025, ("q_dps", "nz_g"), ("linear",), {"pitch": card})
    write(tmp_path / "rec", session, *written)
    log = read_recording(tmp_path / "rec").log
    assert log[0] == META and log[2:] == tuple(written)
    back = log[1]
    assert isinstance(back, SessionEntry)
    assert (back.testpoint, back.dt_s, back.channels, back.sources) == (
        "TP-REPORT", 0.025, ("q_dps", "nz_g"), ("linear",),
    )  # fmt: skip
    assert back.cards["pitch"].to_json() == card.to_json() and back.aircraft == "testplane"


def test_the_recording_answers_by_maneuver(tmp_path: Path, score: Callable[..., Score]) -> None:
    write(tmp_path / "rec", *entries(score))
    rec = read_recording(tmp_path / "rec")
    assert rec.meta == META and rec.session is None and rec.maneuver_numbers == [1]
    maneuver = rec.maneuver(1)
    assert rec.trim_before(maneuver) == {"q_dps": 0.25, "elevator_deg": -1.5}
    assert [e.kind for e in rec.events_in(maneuver)] == ["rate_saturation", "divergence"]
    with pytest.raises(KeyError, match=r"no maneuver 4; it has \[1\]"):
        rec.maneuver(4)


def test_a_score_keeps_every_field_of_an_agreement() -> None:
    assert [f.name for f in dataclasses.fields(Score)] == [
        f.name for f in dataclasses.fields(Agreement)
    ]


def test_a_torn_last_line_is_left_out(tmp_path: Path, score: Callable[..., Score]) -> None:
    written = entries(score)[:2]
    log = write(tmp_path / "rec", *written)
    whole = log.read_text()
    log.write_text(whole + json.dumps({"type": "event", "kind": "stale"})[:20])
    assert read_log(log) == [META, *written]


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ('{"type": "event", "kind": ', "not JSON"),
        ("[1, 2]", "expected a JSON object"),
        ('{"type": "tick", "k": 1}', "unknown entry type 'tick'"),
        (
            '{"type": "event", "kind": "stale", "t_start": 1.0, "t_end": null}',
            "'channel' is missing",
        ),
        ('{"type": "action", "action": "wave"}', "'initialize', 'halt' or 'marker'"),
        (
            '{"type": "maneuver", "number": "one", "t_start": 1, "t_end": 2, "halted_by": "",'
            ' "metrics": {}}',
            "field 'number': expected int",
        ),
    ],
)
def test_a_malformed_line_is_one_error_naming_it(tmp_path: Path, line: str, message: str) -> None:
    log = write(tmp_path / "rec", EventEntry("stale", "q_dps", 1.0, 2.0), HaltEntry(maneuver=None))
    lines = log.read_text().splitlines()
    lines.insert(2, line)  # line 3, with whole lines after it
    log.write_text("\n".join(lines) + "\n")
    with pytest.raises(RecordingError, match=message) as raised:
        read_recording(tmp_path / "rec")
    assert f"{log}, line 3:" in str(raised.value)
