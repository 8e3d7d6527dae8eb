"""The names of what the display writes: recordings stamped in UTC, hard copies that the report
folder serves, and the hidden name of a hard copy being written, which it never offers."""

from __future__ import annotations

import calendar
from pathlib import Path

import numpy as np
import pytest

from overplot.report import ManeuverRecord
from overplot.server.messages import RequestError
from overplot.server.naming import hard_copy_path, partial_path, recording_folder
from overplot.server.reports import list_reports, report_path


def test_a_recording_is_named_by_its_utc_start_and_test_point(tmp_path: Path) -> None:
    at_s = calendar.timegm((2024, 2, 29, 23, 59, 58, 0, 0, 0))  # a leap day, just before midnight
    folder = recording_folder(tmp_path, "TP-1", at_s=at_s)
    assert folder == tmp_path / "20240229T235958Z-TP-1"
    later = recording_folder(tmp_path, "TP-1", at_s=at_s + 3.0)
    assert later.name == "20240301T000001Z-TP-1" and sorted([later, folder]) == [folder, later]


def record(testpoint: str, number: int) -> ManeuverRecord:
    empty = np.zeros(0)
    return ManeuverRecord(
        "demo", testpoint, number, 0.0, 1.0, "quiet", empty, {}, {}, {}, 0.0, [], {}, {}, {}
    )


def test_a_hard_copy_is_served_and_its_partial_file_never(tmp_path: Path) -> None:
    path = hard_copy_path(tmp_path, record("DEMO-TP1-600FPS-H10K", 7))
    partial = partial_path(path)
    assert path.parent == tmp_path == partial.parent
    assert "DEMO-TP1-600FPS-H10K" in path.name and "007" in path.name
    partial.write_bytes(b"%PDF-1.4 half")
    assert list_reports(tmp_path) == []  # still being written: not offered
    with pytest.raises(RequestError) as refused:
        report_path(tmp_path, partial.name)
    assert refused.value.status == 404
    partial.replace(path)
    assert [r["name"] for r in list_reports(tmp_path)] == [path.name]
    assert report_path(tmp_path, path.name) == path.resolve()
