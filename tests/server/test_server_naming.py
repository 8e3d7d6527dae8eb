"""The names of what the display writes: sessions stamped in UTC, their recording folders
claimed once, hard copies that the report folder serves, and a hard copy being written, which
it never offers."""

from __future__ import annotations

import calendar
from pathlib import Path

import pytest

from overplot.paths import PathError
from overplot.server.messages import RequestError
from overplot.server.naming import hard_copy_path, new_session, recording_folder
from overplot.server.reports import list_reports, report_path


def test_a_session_claims_its_recording_folder(tmp_path: Path) -> None:
    at_s = calendar.timegm((2024, 2, 29, 23, 59, 58, 0, 0, 0))
    first = new_session("TP-1", tmp_path, at_s=at_s)
    again = new_session("TP-1", tmp_path, at_s=at_s)  # selected again within the second
    assert (first, again) == ("20240229T235958Z-TP-1", "20240229T235958Z-TP-1-2")
    assert sorted(p.name for p in tmp_path.iterdir()) == [first, again]
    assert new_session("TP-1", None, at_s=at_s) == first  # no recording: nothing made
    assert recording_folder(tmp_path, first).name == "20240229T235958Z-TP-1-3"


def test_a_hard_copy_is_served_and_its_partial_file_never(tmp_path: Path) -> None:
    path = hard_copy_path(tmp_path, "20240229T235958Z-DEMO-TP1-600FPS-H10K", 7)
    assert path.parent == tmp_path and path.name.endswith("DEMO-TP1-600FPS-H10K-maneuver-007.pdf")
    partial = tmp_path / f".{path.name}.x1y2.part"  # as ``paths.write_file`` names it
    partial.write_bytes(b"%PDF-1.4 half")
    assert list_reports(tmp_path) == []  # still being written: not offered
    with pytest.raises(RequestError) as refused:
        report_path(tmp_path, partial.name)
    assert refused.value.status == 404
    partial.replace(path)
    assert [r["name"] for r in list_reports(tmp_path)] == [path.name]
    assert report_path(tmp_path, path.name) == path.resolve()


def test_a_session_name_that_is_a_path_writes_nothing_outside(tmp_path: Path) -> None:
    with pytest.raises(PathError):
        hard_copy_path(tmp_path, "../../x", 1)
    with pytest.raises(PathError):
        new_session("../../x", tmp_path)
    assert list(tmp_path.iterdir()) == []
