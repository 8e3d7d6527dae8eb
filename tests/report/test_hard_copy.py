"""The hard copy of a maneuver record built in the test: its pages, channels, events and
scores, read back from the PDF with pdftotext."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from overplot.report import ManeuverRecord, hard_copy_name, write_hard_copies, write_hard_copy
from overplot.report.time_history import CHANNELS_PER_PAGE


def pages_of(path: Path) -> list[str]:
    text = subprocess.run(
        ["pdftotext", "-layout", str(path), "-"], capture_output=True, text=True, check=True
    ).stdout
    return text.split("\f")[:-1]  # a form feed ends every page


def test_the_pages_are_summary_quick_look_channels_and_surfaces(
    record: ManeuverRecord, tmp_path: Path
) -> None:
    pages = pages_of(write_hard_copy(record, tmp_path / hard_copy_name("S", record.number)))
    compared = ["q_dps", "nz_g", "alpha_deg", "theta_deg", "beta_deg"]
    channel_pages = -(-len(compared) // CHANNELS_PER_PAGE)
    assert len(pages) == 3 + channel_pages
    for n, page in enumerate(pages, start=1):
        assert f"page {n} of {len(pages)}" in page
        assert "aircraft testplane" in page and "test point TP-REPORT" in page
        assert "maneuver 7, 1.00 to 7.97 s (quiet)" in page
    summary, quick_look, *channels, surfaces = pages
    assert "Models" in summary and "longitudinal: surfaces-driven, 2 states" in summary
    assert "made up for the test" in summary
    assert "elevator_deg -1.5" in summary and "alpha_deg 2" in summary  # the trim
    assert "Quick look: pitch mode" in quick_look
    on_pages = ["\n".join(channels).count(f"{c}\n") for c in compared]
    assert all(on_pages), dict(zip(compared, on_pages, strict=True))
    assert "elevator_deg" in surfaces and "rate (deg/s)" in surfaces
    assert "Surfaces: measured positions and rates" in surfaces and "beta_deg" not in surfaces


def test_the_summary_lists_every_event_and_every_score(
    record: ManeuverRecord, tmp_path: Path
) -> None:
    summary = pages_of(write_hard_copy(record, tmp_path / "m.pdf"))[0]
    lines = summary.splitlines()
    saturation = next(line for line in lines if "rate_saturation" in line)
    assert "elevator_deg" in saturation and "1.000 to 1.100 s" in saturation
    assert "rate limit 60 deg/s" in saturation
    divergence = next(line for line in lines if "divergence" in line)
    assert "1.200 to open s" in divergence  # still open when the maneuver ended
    for heading in ("linear verdict", "linear U", "linear noise", "nonlinear U", "nonlinear max"):
        assert heading in summary
    q_row = next(line for line in lines if line.split()[:1] == ["q_dps"])
    assert q_row.split()[1:] == [
        "disagrees", "0.210", "0.25", "0.02", "0.75", "agrees", "0.010", "0.25", "0.02", "0.75"
    ]  # fmt: skip
    # Not excited: the verdict says so and U is left blank (a U of noise says nothing).
    beta_row = next(line for line in lines if line.split()[:1] == ["beta_deg"])
    assert beta_row.split()[1:] == ["not", "excited", "0.25", "0.02", "0.75"]


def test_a_record_without_events_says_so(record: ManeuverRecord, tmp_path: Path) -> None:
    record.events = []
    summary = pages_of(write_hard_copy(record, tmp_path / "m.pdf"))[0]
    listed = summary.split("Events")[1].split("Agreement")[0].split()
    assert listed == ["none"]  # one word: no time span of an event that is not there


def test_several_maneuvers_go_one_after_the_other(record: ManeuverRecord, tmp_path: Path) -> None:
    pages = pages_of(write_hard_copies([record, record], tmp_path / "both.pdf"))
    assert len(pages) == 2 * 5 and "page 5 of 5" in pages[4] and "page 1 of 5" in pages[5]
    with pytest.raises(ValueError, match="no maneuver"):
        write_hard_copies([], tmp_path / "none.pdf")


def test_the_file_name_carries_the_session_and_the_number(record: ManeuverRecord) -> None:
    assert hard_copy_name("20240229T235958Z-TP-REPORT", 7) == (
        "20240229T235958Z-TP-REPORT-maneuver-007.pdf"
    )
