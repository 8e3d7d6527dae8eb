"""A file of two recordings back to back (the second's time starts again) reads as two streams,
as a restarted live source does (telemetry/continuity.py): every frame of both is kept but the
two that confirm the new stream, whatever the file kind; a duplicated frame is still dropped."""

from __future__ import annotations

import datetime as dt
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
import scipy.io

from overplot.telemetry.ch10_writer import Ch10Writer
from overplot.telemetry.continuity import CONFIRM_FRAMES
from overplot.telemetry.frame import Frame
from overplot.telemetry.sources import open_frames, open_writer

RunGenerator = Callable[..., list[Frame]]
RATE_HZ = 40.0
N = 120  # 3 s a recording


def _write(frames: list[Frame], path: Path) -> None:
    writer = open_writer(path, frames[0].schema, frame_rate_hz=RATE_HZ)
    for frame in frames:
        writer.write(frame)
    writer.close()


def _joined(parts: list[Path], path: Path) -> None:
    """The files ``parts`` (one kind, one schema) as one file, rows in the order given: what
    a ground station exports when its recorder was restarted (our writers refuse time going
    back, so the parts are joined by each format's own library)."""
    if path.suffix == ".csv":
        header, *_ = parts[0].read_text().splitlines()
        rows = [line for p in parts for line in p.read_text().splitlines()[1:]]
        path.write_text("\n".join([header, *rows]) + "\n")
    elif path.suffix == ".parquet":
        pq.write_table(pa.concat_tables([pq.read_table(p) for p in parts]), path)
    else:
        loaded = [scipy.io.loadmat(p) for p in parts]
        names = [k for k in loaded[0] if not k.startswith("__")]
        joined = {k: np.concatenate([m[k].ravel() for m in loaded]) for k in names}
        scipy.io.savemat(path, joined)


@pytest.mark.parametrize("suffix", [".csv", ".parquet", ".mat"])
def test_a_table_of_two_recordings_is_two_streams(
    run_generator: RunGenerator, tmp_path: Path, suffix: str
) -> None:
    run = run_generator(n_frames=N, rate_hz=RATE_HZ)
    parts = [tmp_path / f"a{suffix}", tmp_path / f"b{suffix}", tmp_path / f"c{suffix}"]
    _write(run, parts[0])
    _write([run[5]], parts[1])  # repeated: out of order, dropped
    _write(run, parts[2])  # the recorder started again
    path = tmp_path / f"two{suffix}"
    _joined(parts, path)
    frames = open_frames(path)
    times = [f.t_s for f in frames]
    lost = CONFIRM_FRAMES - 1  # the new stream's first frames wait for their confirmation
    assert times == [f.t_s for f in run] + [f.t_s for f in run[lost:]]
    assert frames.input.to_dict() == {
        "frames_read": 2 * N + 1,
        "rejected": {"time_not_increasing": 1 + lost},
    }


def test_a_chapter_10_file_of_two_recordings_is_two_streams(
    run_generator: RunGenerator, tmp_path: Path
) -> None:
    run = run_generator(n_frames=N, rate_hz=RATE_HZ)
    one = tmp_path / "one.ch10"
    writer = Ch10Writer(run[0].schema, one, RATE_HZ, date=dt.date(2026, 3, 4))
    for frame in run:
        writer.write(frame)
    writer.close()
    both = tmp_path / "both.ch10"
    both.write_bytes(one.read_bytes() * 2)  # the recorder started again
    times = [f.t_s for f in open_frames(both)]
    lost = CONFIRM_FRAMES - 1
    assert times == [f.t_s for f in run] + [f.t_s for f in run[lost:]]
