"""A recording cut anywhere (issue 14, item 7): each of its files truncated at many offsets
reads back to its last whole batch or line, and the real ``overplot report`` and ``overplot
identify`` on it work or say what is missing, in lines of their own, never a traceback."""

from __future__ import annotations

import itertools
import json
import os
import random
import shutil
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pyarrow as pa
import pyarrow.ipc as ipc
import pytest

from demo_run import DemoRun
from overplot.record import read_recording
from overplot_command import overplot as run_overplot

STREAMS = ("paired.arrows", "frames.arrows")
RANDOM_CUTS = 32  # offsets drawn at random in each file, besides its records' ends
SEED = 14  # the same draw every run


def overplot(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return run_overplot(*args, cwd=cwd, env={**os.environ, "PYTHONUNBUFFERED": "1"})


@pytest.fixture(scope="module")
def recording(demo_run: DemoRun) -> Path:
    """``overplot demo --headless`` (the session's one run): three maneuvers in 36 s."""
    return demo_run.recording


def batch_ends(path: Path) -> list[tuple[int, int]]:
    """Where each batch of an Arrow stream ends (bytes) and the rows up to it, from pyarrow
    reading the whole file: the independent account of what a cut file still holds."""
    ends = []
    rows = 0
    with pa.OSFile(str(path), "rb") as source:
        reader = ipc.open_stream(source)
        for batch in reader:
            rows += batch.num_rows
            ends.append((source.tell(), rows))
    return ends


def schema_end(path: Path) -> int:
    """Where an Arrow stream's schema message ends (bytes), from pyarrow opening it."""
    with pa.OSFile(str(path), "rb") as source:
        ipc.open_stream(source)
        return int(source.tell())


def cuts_of(record_ends: list[int], size: int) -> list[int]:
    """Where to cut a file of ``size`` bytes whose records (a stream's schema and batches, a
    log's lines) end at ``record_ends``: at nothing and one byte, at each record's end, a byte
    either side of it and its middle, and at ``RANDOM_CUTS`` offsets drawn at random; the
    longest first. A cut reads back to the records whole before it, so these are all its
    cases (a cut record's first byte, its last, whole, inside, its end exactly): a cut every
    few hundred bytes, as before, adds only more of the same at a hundred times the cost."""
    cuts = {0, 1, size, *random.Random(SEED).sample(range(size + 1), RANDOM_CUTS)}
    for start, end in itertools.pairwise([0, *record_ends]):
        cuts |= {end - 1, end, end + 1, (start + end) // 2}
    return sorted((c for c in cuts if 0 <= c <= size), reverse=True)


def cut_copy(recording: Path, folder: Path, name: str, size: int) -> Path:
    shutil.copytree(recording, folder)
    os.truncate(folder / name, size)
    return folder


@pytest.mark.parametrize("name", STREAMS)
def test_a_stream_cut_anywhere_reads_back_to_its_last_whole_batch(
    recording: Path, tmp_path: Path, name: str
) -> None:
    ends = batch_ends(recording / name)
    column = "paired" if name.startswith("paired") else "frames"
    size = (recording / name).stat().st_size
    assert len(ends) >= 3 and ends[-1][0] <= size
    folder = cut_copy(recording, tmp_path / "cut", name, size)
    offsets = cuts_of([schema_end(recording / name), *(end for end, _ in ends)], size)
    for offset in offsets:  # one copy, cut shorter and shorter
        os.truncate(folder / name, offset)
        held = getattr(read_recording(folder), column)
        whole = max((rows for end, rows in ends if end <= offset), default=0)
        assert (len(held["t"]) if "t" in held else 0) == whole, offset


def test_a_log_cut_anywhere_reads_back_to_its_last_whole_line(
    recording: Path, tmp_path: Path
) -> None:
    text = (recording / "log.jsonl").read_bytes()
    folder = cut_copy(recording, tmp_path / "cut", "log.jsonl", len(text))
    line_ends = [i + 1 for i, byte in enumerate(text) if byte == ord("\n")]
    assert len(line_ends) >= 10
    for offset in cuts_of(line_ends, len(text)):  # a line's end - 1: JSON without its newline
        os.truncate(folder / "log.jsonl", offset)
        kept = text[:offset].split(b"\n")
        torn = kept.pop()  # "" after a whole line
        try:
            whole = len(kept) + (1 if torn and json.loads(torn) is not None else 0)
        except ValueError:
            whole = len(kept)
        assert len(read_recording(folder).log) == whole, offset


def offsets_to_try(recording: Path) -> list[tuple[str, int]]:
    """Each stream's last two batches: their boundaries, a byte either side, their middles;
    the stream cut to nothing, to its schema alone, and 100 bytes short (issue 14's case); the
    log cut at and inside its first and last lines. (Within a batch every cut reads back
    alike: the tests above show it at each batch's ends, middle and random offsets.)"""
    cuts: set[tuple[str, int]] = set()
    for name in STREAMS:
        size = (recording / name).stat().st_size
        ends = [0] + [end for end, _ in batch_ends(recording / name)]
        for before, end in list(itertools.pairwise(ends))[-2:]:
            cuts |= {(name, before + 1), (name, (before + end) // 2), (name, end - 1)}
        cuts |= {(name, 0), (name, ends[1] - 1), (name, size - 100)}
    text = (recording / "log.jsonl").read_bytes()
    line_ends = [i + 1 for i, byte in enumerate(text) if byte == ord("\n")]
    for end in [*line_ends[:2], *line_ends[-2:]]:
        cuts |= {("log.jsonl", end), ("log.jsonl", end - 30)}
    return sorted(cuts)


def read_back(folder: Path) -> str:
    """What ``read_recording`` gives the commands of a folder, written out: each stream's
    columns and their lengths, and the log's entries."""
    held = read_recording(folder)
    streams = [{c: len(v) for c, v in columns.items()} for columns in (held.frames, held.paired)]
    return repr((streams, held.log))


def distinct_read_backs(
    recording: Path, folder: Path, cuts: list[tuple[str, int]]
) -> dict[tuple[str, int], Path]:
    """One cut copy for each different thing ``read_recording`` reads back from ``cuts``.
    ``report`` and ``identify`` read a recording only through ``read_recording`` (cli/replay.py,
    cli/identify.py), so two cuts it reads back alike (a torn batch's first byte and its
    last, the stream 100 bytes short) are one input to them: run once, they cover both. The
    tests above check what it reads back at every record's ends and at random offsets."""
    kept: dict[tuple[str, str], tuple[tuple[str, int], Path]] = {}
    for name, offset in cuts:
        copy = cut_copy(recording, folder / f"{name}-{offset}", name, offset)
        key = (name, read_back(copy))
        if key in kept:
            shutil.rmtree(copy)
        else:
            kept[key] = ((name, offset), copy)
    return dict(kept.values())


def test_report_and_identify_on_a_recording_cut_anywhere_never_trace_back(
    recording: Path, tmp_path: Path
) -> None:
    cuts = offsets_to_try(recording)
    copies = distinct_read_backs(recording, tmp_path, cuts)
    # every class of cut is still there: each stream unreadable (cut to nothing or inside its
    # first batch), or cut inside either of its last two batches; the log holding 0, 1 or 2
    # lines, or all but 2, all but 1, all of them
    assert len(copies) >= 2 * 3 + 6, sorted(copies)

    def run(cut: tuple[str, int]) -> list[str]:
        folder = copies[cut]
        problems = []
        for command in (["report", str(folder), "--out", "r.pdf"], ["identify", str(folder)]):
            done = overplot(*command, cwd=folder)
            said = [line for line in done.stderr.splitlines() if line.strip()]
            if done.returncode not in (0, 1) or "Traceback" in done.stderr:
                problems.append(f"{cut} {command[0]}: exit {done.returncode}\n{done.stderr}")
            elif not all(line.startswith("overplot: ") for line in said):
                problems.append(f"{cut} {command[0]}: not one-line messages: {said}")
            elif done.returncode == 1 and not said:
                problems.append(f"{cut} {command[0]}: failed without a word")
            elif command[0] == "report" and done.returncode == 0:
                info = subprocess.run(
                    ["pdfinfo", str(folder / "r.pdf")], capture_output=True, text=True
                )
                if info.returncode != 0:
                    problems.append(f"{cut} report: exit 0 but no whole PDF")
        return problems

    with ThreadPoolExecutor(max_workers=2) as pool:
        problems = [p for found in pool.map(run, sorted(copies)) for p in found]
    assert not problems, "\n".join(problems[:5])
    assert len(cuts) >= 20
