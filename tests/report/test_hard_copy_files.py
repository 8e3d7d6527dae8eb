"""The files a hard copy is written to: the session's names, the first free name (never a
file replaced), a whole file or none under the final name."""

from __future__ import annotations

import calendar
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from overplot.paths import PathError, claim_folder, inside, publish, write_file
from overplot.report import ManeuverRecord, hard_copy_name, session_name, write_hard_copy


def test_a_session_is_named_by_its_utc_start_and_test_point() -> None:
    at_s = calendar.timegm((2024, 2, 29, 23, 59, 58, 0, 0, 0))  # a leap day, just before midnight
    assert session_name("TP-1", at_s=at_s) == "20240229T235958Z-TP-1"
    later = session_name("TP-1", at_s=at_s + 3.0)
    assert later == "20240301T000001Z-TP-1" and sorted([later, "20240229T235958Z-TP-1"])[1] == later


def test_a_session_hard_copy_never_replaces_a_file(record: ManeuverRecord, tmp_path: Path) -> None:
    wanted = tmp_path / hard_copy_name("S", 7)
    wanted.write_bytes(b"an earlier session's hard copy")
    first = write_hard_copy(record, wanted, replace=False)
    second = write_hard_copy(record, wanted, replace=False)
    assert wanted.read_bytes() == b"an earlier session's hard copy"
    assert [first.name, second.name] == ["S-maneuver-007-2.pdf", "S-maneuver-007-3.pdf"]
    assert first.read_bytes().startswith(b"%PDF") and second.read_bytes().startswith(b"%PDF")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [wanted.name, first.name, second.name]
    )  # no partial file left behind


def test_a_named_output_is_replaced_whole(record: ManeuverRecord, tmp_path: Path) -> None:
    out = tmp_path / "out.pdf"
    out.write_bytes(b"old")
    assert write_hard_copy(record, out) == out and out.read_bytes().startswith(b"%PDF")


def test_a_write_that_fails_leaves_neither_the_file_nor_its_partial(tmp_path: Path) -> None:
    def fails(partial: Path) -> None:
        partial.write_bytes(b"%PDF half")
        raise RuntimeError("the printer died")

    for replace in (True, False):
        with pytest.raises(RuntimeError):
            write_file(tmp_path / "m.pdf", fails, replace=replace)
    assert list(tmp_path.iterdir()) == []


def test_folders_are_claimed_once(tmp_path: Path) -> None:
    names = [claim_folder(tmp_path, "20240229T235958Z-TP-1").name for _ in range(3)]
    assert names == ["20240229T235958Z-TP-1", "20240229T235958Z-TP-1-2", "20240229T235958Z-TP-1-3"]


@pytest.mark.parametrize(
    "name", ["../x", "/etc/passwd", "a/b", "..", ".hidden", "", "a\\b", "a b", "x\x00y", "é"]
)
def test_a_name_that_is_not_a_plain_file_name_is_refused(tmp_path: Path, name: str) -> None:
    with pytest.raises(PathError):
        inside(tmp_path, name)


def test_a_link_out_of_the_folder_is_refused(tmp_path: Path) -> None:
    (tmp_path / "in").mkdir()
    (tmp_path / "in" / "out.pdf").symlink_to(tmp_path / "elsewhere.pdf")
    with pytest.raises(PathError):
        inside(tmp_path / "in", "out.pdf")
    partial = tmp_path / "in" / ".p.part"
    partial.write_bytes(b"x")
    assert publish(partial, tmp_path / "in" / "out.pdf").name == "out-2.pdf"
    assert not (tmp_path / "elsewhere.pdf").exists()


WRITER = """
import sys, time
from pathlib import Path
from overplot.paths import write_file
def slow(partial):
    with partial.open("wb") as f:
        f.write(b"%PDF-1.4 half")
        f.flush()
        print("writing", flush=True)
        time.sleep(60)
write_file(Path(sys.argv[1]), slow, replace=sys.argv[2] == "replace")
"""


@pytest.mark.parametrize("mode", ["replace", "publish"])
def test_a_writer_killed_mid_file_leaves_no_final_name(tmp_path: Path, mode: str) -> None:
    final = tmp_path / "m.pdf"
    with subprocess.Popen(
        [sys.executable, "-c", WRITER, str(final), mode], stdout=subprocess.PIPE, text=True
    ) as writer:
        assert writer.stdout is not None and writer.stdout.readline() == "writing\n"
        os.kill(writer.pid, signal.SIGKILL)
        writer.wait(timeout=10)
    time.sleep(0.05)
    assert not final.exists()
    assert all(p.name.startswith(".") for p in tmp_path.iterdir())  # only a hidden partial


def test_a_file_written_whole_has_a_new_file_s_permissions(tmp_path: Path) -> None:
    (tmp_path / "plain").touch()
    written = write_file(tmp_path / "m.json", lambda p: p.write_text("{}"), replace=False)
    assert written.stat().st_mode == (tmp_path / "plain").stat().st_mode
