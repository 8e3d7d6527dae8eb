"""The campaign says what ran how: a flight the batch path refuses is named with the reason
and run live, whether the nonlinear prediction flew compiled, and a recording's markers."""

import json
from pathlib import Path

import pyarrow.parquet as pq

from overplot.aircraft.f16 import F16
from overplot.aircraft.registry import make_aircraft
from overplot.campaign.flight import flight_run, recording_markers
from overplot.campaign.plan import Flight
from overplot.record import PREROLL_S, MarkerEntry
from overplot.record.log import entry_json

from .conftest import FLOWN


def test_a_flight_with_a_gap_runs_live_and_says_why(campaign_folder: Path, tmp_path: Path) -> None:
    """Half a second of frames cut out of a flight (its first 16 s, for speed: its pitch
    doublets): a gap only the live session handles."""
    table = pq.read_table(campaign_folder / "flights" / FLOWN["TP-500"])
    t = table.column("t").to_numpy()
    keep = (t < 16.0) & ((t < 15.0) | (t >= 15.5))
    pq.write_table(table.filter(keep), tmp_path / "gap.parquet")
    run = flight_run(Flight("gappy", tmp_path / "gap.parquet", "TP-500"),
                     campaign_folder / "bank", nonlinear=False)  # fmt: skip
    assert run.path == "live" and run.live_reason is not None and "gap" in run.live_reason
    assert run.nonlinear_compiled is None  # none asked for
    assert run.rows  # and it ran: its maneuvers are there


def test_the_summary_says_each_flight_ran_batched_and_compiled(local_run: Path) -> None:
    summary = json.loads((local_run / "summary.json").read_text())
    compiled = isinstance(make_aircraft("demo"), F16)  # the F-16 kernel's airframe compiles
    assert compiled
    for flight in summary["flights"]:
        assert flight["path"] == "batch" and flight["live_reason"] is None
        assert flight["nonlinear_compiled"] is compiled
        assert flight["markers"] == []  # flight files carry none
    assert summary["ran_live"] == [] and summary["nonlinear_not_compiled"] == []


def test_a_recordings_markers_name_the_maneuver_they_fall_in(tmp_path: Path) -> None:
    """Markers in a maneuver, in its pre-roll and between maneuvers (``MarkerEntry.within``'s
    window: the pre-roll before the start to the end)."""
    markers = [
        MarkerEntry(30.0, "between"),
        MarkerEntry(12.0, "in the doublet"),
        MarkerEntry(40.0 - PREROLL_S / 2, "pre-roll of the second"),
    ]
    (tmp_path / "log.jsonl").write_text(
        "".join(json.dumps(entry_json(m)) + "\n" for m in markers), encoding="utf-8"
    )
    maneuvers = [{"number": 1, "t_start": 10.0, "t_end": 20.0},
                 {"number": 2, "t_start": 40.0, "t_end": 50.0}]  # fmt: skip
    assert recording_markers(tmp_path, maneuvers) == [
        {"t_s": 12.0, "text": "in the doublet", "maneuver": 1},
        {"t_s": 30.0, "text": "between", "maneuver": None},
        {"t_s": 40.0 - PREROLL_S / 2, "text": "pre-roll of the second", "maneuver": 2},
    ]
