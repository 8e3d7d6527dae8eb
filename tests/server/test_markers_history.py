"""The engineers' markers and the maneuver history over HTTP: who may drop a marker, where it
goes (the recording's log, the hard copy's text), and the history's rows and frames, checked
against the recording read back and the PDF read with pdftotext."""

from __future__ import annotations

import json
import subprocess
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from overplot.record import MarkerEntry, read_recording
from overplot.record.log import entry_json, parse_entry

ENGINEER = "engineer-secret-1"
TEXT = "pilot reports buffet"


def test_a_marker_is_one_log_line_read_back_as_it_was() -> None:
    marker = MarkerEntry(t=12.5, text=TEXT)
    line = json.loads(json.dumps(entry_json(marker)))
    assert line == {"type": "action", "action": "marker", "t": 12.5, "text": TEXT}
    assert parse_entry(line) == marker


@pytest.fixture(scope="module")
def marked(
    start_display: Callable[..., Any], tmp_path_factory: pytest.TempPathFactory, wait: Any
) -> Iterator[tuple[Any, float]]:
    """A display recording, one maneuver marked with a marker dropped in it, then halted."""
    record_dir = tmp_path_factory.mktemp("recordings")
    with start_display(record_dir=record_dir, engineer_token=ENGINEER) as server:
        server.record_dir = record_dir
        server.initialize_when_quiet()
        wait(lambda: server.status()["maneuver"]["state"] == "armed", what="armed")
        server.feeder.release()
        wait(lambda: server.status()["maneuver"]["state"] == "active", timeout_s=3.0,
             what="a maneuver")  # fmt: skip
        code, body = server.post("/api/marker", {"text": TEXT}, token=ENGINEER)
        assert code == 200, body
        code, _ = server.post("/api/halt", {}, token=server.token)
        assert code == 200
        server.feeder.quiet()  # no more maneuvers
        yield server, body["marker"]["t_s"]
        printed = lambda: all(r["report"] for r in server.get("/api/maneuvers")[1]["maneuvers"])  # noqa: E731
        wait(printed, timeout_s=120.0, what="every hard copy printed")  # the server stops after


def test_only_an_engineer_or_the_operator_drops_a_marker(marked: tuple[Any, float]) -> None:
    server, _ = marked
    for token in (None, "not-the-token"):
        code, body = server.post("/api/marker", {"text": "x"}, token=token)
        assert code == 403 and "engineer token" in body["error"]
    code, body = server.post("/api/marker", {"t_s": 1.0, "text": "by the operator"},
                             token=server.token)  # fmt: skip
    assert code == 200 and body["marker"] == {"t_s": 1.0, "text": "by the operator"}
    assert server.post("/api/marker", {"text": ""}, token=ENGINEER)[0] == 400
    assert server.post("/api/marker", {"text": "x" * 81}, token=ENGINEER)[0] == 400
    # an engineer is not the operator
    assert server.post("/api/halt", {}, token=ENGINEER)[0] == 403
    assert server.get("/api/operator", token=ENGINEER)[1] == {"operator": False, "engineer": True}


def test_the_marker_is_in_the_recording_and_the_hard_copy(
    marked: tuple[Any, float], wait: Any
) -> None:
    server, t_s = marked
    wait(lambda: server.get("/api/maneuvers")[1]["maneuvers"][:1]
         and server.get("/api/maneuvers")[1]["maneuvers"][0]["report"], timeout_s=60.0,
         what="the hard copy")  # fmt: skip
    row = server.get("/api/maneuvers")[1]["maneuvers"][0]
    (folder,) = [p for p in Path(server.record_dir).iterdir() if p.is_dir()]
    recording = read_recording(folder)
    assert MarkerEntry(t=t_s, text=TEXT) in recording.entries(MarkerEntry)
    entry = recording.maneuver(1)
    assert entry.t_start <= t_s <= entry.t_end
    pdf = server.report_dir / row["report"].removeprefix("/reports/")
    text = subprocess.run(["pdftotext", "-layout", str(pdf), "-"], capture_output=True,
                          text=True, check=True).stdout  # fmt: skip
    assert TEXT in text and f"{t_s:.3f}" in text


def test_the_history_lists_the_maneuver_and_serves_its_frames(marked: tuple[Any, float]) -> None:
    server, _ = marked
    row = server.get("/api/maneuvers")[1]["maneuvers"][0]
    (folder,) = [p for p in Path(server.record_dir).iterdir() if p.is_dir()]
    recording = read_recording(folder)
    entry = recording.maneuver(1)
    assert row["number"] == 1 and row["session"] == folder.name
    assert row["t_start_s"] == pytest.approx(entry.t_start) and row["halted_by"] == entry.halted_by
    linear = entry.metrics["linear"]
    assert {v["channel"]: v["verdict"] for v in row["verdicts"]} == {
        c: s.verdict for c, s in linear.items() if c in {v["channel"] for v in row["verdicts"]}
    }
    code, view = server.get(row["frames"])
    assert code == 200 and view["session"]["type"] == "session"
    frames = view["history"]["frames"]
    keep = entry.span(recording.paired["t"])
    assert [f["t"] for f in frames] == pytest.approx(list(recording.paired["t"][keep]))
    channels = [c["name"] for c in view["session"]["channels"]]
    k = channels.index("q_dps")
    measured = np.array([np.nan if f["flight"][k] is None else f["flight"][k] for f in frames])
    trim = recording.trim_before(entry) or {}
    want = recording.paired["flight.q_dps"][keep]
    assert np.allclose(measured + trim.get("q_dps", 0.0), want, atol=1e-4, equal_nan=True) or (
        np.allclose(measured, want, atol=1e-4, equal_nan=True)
    )
    assert server.get("/api/maneuvers/no-such-session/1")[0] == 404
    assert server.get(f"/api/maneuvers/{folder.name}/9")[0] == 404
