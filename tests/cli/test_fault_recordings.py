"""A recording cut anywhere (issue 14, item 7): each of its files truncated at many offsets
reads back to its last whole batch or line, and the real ``overplot report`` and ``overplot
identify`` on it work or say what is missing, in lines of their own, never a traceback."""

from __future__ import annotations

import itertools
import json
import os
import shutil
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pyarrow as pa
import pyarrow.ipc as ipc
import pytest

from overplot.record import read_recording
from overplot_command import overplot as run_overplot

STREAMS = ("paired.arrows", "frames.arrows")
STEP_BYTES = 256


def overplot(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return run_overplot(*args, cwd=cwd, env={**os.environ, "PYTHONUNBUFFERED": "1"})


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real recording: ``overplot demo --headless``, three maneuvers in 36 s."""
    out = tmp_path_factory.mktemp("demo")
    run = overplot("demo", "--headless", "--duration", "36", "--out", str(out), cwd=out)
    assert run.returncode == 0, run.stderr
    (folder,) = [p.parent for p in out.glob("*/log.jsonl")]
    return folder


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
    for offset in range(size, -1, -STEP_BYTES):  # one copy, cut shorter and shorter
        os.truncate(folder / name, offset)
        held = getattr(read_recording(folder), column)
        whole = max((rows for end, rows in ends if end <= offset), default=0)
        assert (len(held["t"]) if "t" in held else 0) == whole, offset


def test_a_log_cut_anywhere_reads_back_to_its_last_whole_line(
    recording: Path, tmp_path: Path
) -> None:
    text = (recording / "log.jsonl").read_bytes()
    folder = cut_copy(recording, tmp_path / "cut", "log.jsonl", len(text))
    for offset in range(len(text), -1, -STEP_BYTES // 4):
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
    alike: the tests above show it for every few hundred bytes.)"""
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


def test_report_and_identify_on_a_recording_cut_anywhere_never_trace_back(
    recording: Path, tmp_path: Path
) -> None:
    cuts = offsets_to_try(recording)

    def run(cut: tuple[str, int]) -> list[str]:
        name, offset = cut
        folder = cut_copy(recording, tmp_path / f"{name}-{offset}", name, offset)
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
        problems = [p for found in pool.map(run, cuts) for p in found]
    assert not problems, "\n".join(problems[:5])
    assert len(cuts) >= 20
