"""The hard copies: only plain PDF names of the report folder are ever opened."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from overplot.server.messages import RequestError
from overplot.server.reports import list_reports, report_path


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    reports = tmp_path / "reports"
    reports.mkdir()
    (reports / "maneuver-001.pdf").write_bytes(b"%PDF-1 one")
    (reports / "maneuver-002.pdf").write_bytes(b"%PDF-1 two")
    os.utime(reports / "maneuver-001.pdf", (1_000_000, 1_000_000))
    (reports / "notes.txt").write_text("not a hard copy")
    (reports / "sub").mkdir()
    (reports / "sub" / "inner.pdf").write_bytes(b"%PDF-1 inner")
    secret = tmp_path / "secret.pdf"
    secret.write_bytes(b"SECRET")
    (reports / "link.pdf").symlink_to(secret)
    (reports / "inner-link.pdf").symlink_to(reports / "maneuver-002.pdf")
    return reports


def test_the_list_has_the_pdfs_newest_first(folder: Path) -> None:
    names = [r["name"] for r in list_reports(folder)]
    # Only regular files: a symbolic link is neither listed nor served, wherever it points.
    assert names == ["maneuver-002.pdf", "maneuver-001.pdf"]
    first = list_reports(folder)[0]
    assert first["url"] == f"/reports/{first['name']}" and first["size_bytes"] > 0
    assert list_reports(folder / "missing") == []


@pytest.mark.parametrize(
    "name",
    [
        "../secret.pdf",
        "..",
        "..%2Fsecret.pdf",
        "/etc/passwd",
        "/tmp/secret.pdf",
        "sub/inner.pdf",
        "sub\\inner.pdf",
        ".hidden.pdf",
        "notes.txt",
        "maneuver-001.pdf\x00.txt",
        "link.pdf",  # a symbolic link that leads out of the folder
        "inner-link.pdf",  # a symbolic link, even to a hard copy of the folder
        "missing.pdf",
        "",
    ],
)
def test_anything_but_a_plain_pdf_of_the_folder_is_not_found(folder: Path, name: str) -> None:
    with pytest.raises(RequestError) as refused:
        report_path(folder, name)
    assert refused.value.status == 404


def test_a_hard_copy_of_the_folder_is_found(folder: Path) -> None:
    assert report_path(folder, "maneuver-002.pdf").read_bytes() == b"%PDF-1 two"
