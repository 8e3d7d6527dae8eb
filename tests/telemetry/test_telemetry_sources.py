"""The one source opener: every file kind through one registry, with the one channel map.

The same flight written as CSV, Parquet, MATLAB and Chapter 10 reads back identically through
``open_frames`` and ``read_table``, with or without a map; a map's scale, offset and unit
conversion give the closed forms on every kind; an unknown suffix is one line naming the
kinds known; a MATLAB file from elsewhere (its own names, time in ms) reads through a map.
"""

from __future__ import annotations

import datetime as dt
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import scipy.io

from overplot.channels import Schema
from overplot.errors import DecodeError
from overplot.telemetry.ch10_writer import Ch10Writer
from overplot.telemetry.channel_map import ChannelMap
from overplot.telemetry.frame import Frame
from overplot.telemetry.mat import read_mat
from overplot.telemetry.sources import KINDS, file_kind, open_frames, open_writer, read_table
from overplot.telemetry.tables import FrameTable

RunGenerator = Callable[..., list[Frame]]

RATE_HZ = 40.0
SUFFIXES = [".csv", ".parquet", ".pq", ".mat", ".ch10", ".c10"]


def _write(run: list[Frame], path: Path) -> None:
    if file_kind(path).name == "Chapter 10":  # a fixed date: the file's time is source time
        writer = Ch10Writer(run[0].schema, path, RATE_HZ, date=dt.date(2026, 3, 4))
    else:
        writer = open_writer(path, run[0].schema, frame_rate_hz=RATE_HZ)
    for frame in run:
        writer.write(frame)
    writer.close()


@pytest.mark.parametrize("suffix", SUFFIXES)
def test_every_kind_gives_back_the_same_flight(
    run_generator: RunGenerator, tmp_path: Path, suffix: str
) -> None:
    run = run_generator(n_frames=120, rate_hz=RATE_HZ)
    path = tmp_path / f"run{suffix.upper() if suffix == '.csv' else suffix}"  # any case
    _write(run, path)
    frames = list(open_frames(path))
    assert len(frames) == len(run)
    for sent, got in zip(run, frames, strict=True):
        assert got.schema == sent.schema and got.same_sample(sent), f"{suffix}: {got}"
    table = read_table(path)
    np.testing.assert_array_equal(table.t_s, [f.t_s for f in run])
    np.testing.assert_array_equal(table.values, np.array([f.values for f in run]))


MAP = """
[parameters.alpha_deg]        # the file's alpha, in radians, biased
channel = "alpha_deg"
from_unit = "rad"
offset = 0.01

[parameters.q_dps]
channel = "q_dps"
scale = -2.0                  # the opposite sign, half the gain

[parameters.vt_fps]
channel = "vt_fps"
from_unit = "kt"
"""


def test_one_map_maps_every_kind_to_its_closed_form(
    run_generator: RunGenerator, tmp_path: Path
) -> None:
    run = run_generator(n_frames=80, rate_hz=RATE_HZ)
    raw = np.array([f.values for f in run])
    schema = run[0].schema
    alpha, q, vt = (raw[:, schema.index(c)] for c in ("alpha_deg", "q_dps", "vt_fps"))
    expected = np.column_stack(
        [(alpha + 0.01) * 180.0 / math.pi, -2.0 * q, vt * 1852.0 / 3600.0 / 0.3048]
    )
    cmap = ChannelMap.from_toml(MAP, source="map.toml")
    for kind in KINDS:
        path = tmp_path / f"run{kind.suffixes[0]}"
        _write(run, path)
        table = read_table(path, cmap)
        assert table.schema.names == ("alpha_deg", "q_dps", "vt_fps"), kind.name
        np.testing.assert_allclose(table.values, expected, rtol=1e-14, err_msg=kind.name)
        np.testing.assert_array_equal(table.t_s, [f.t_s for f in run])
        streamed = list(open_frames(path, cmap))
        np.testing.assert_array_equal(np.array([f.values for f in streamed]), table.values)


def test_an_unknown_kind_is_one_line_naming_the_kinds_known(tmp_path: Path) -> None:
    for call in (
        lambda: open_frames(tmp_path / "run.xlsx"),
        lambda: read_table(tmp_path / "run.xlsx"),
        lambda: open_writer(tmp_path / "run.xlsx", Schema.of(["q_dps"]), frame_rate_hz=1.0),
    ):
        with pytest.raises(DecodeError) as info:
            call()
        message = str(info.value)
        assert "\n" not in message and info.value.reason == "unsupported"
        assert message.startswith(f"{tmp_path / 'run.xlsx'}: unknown file kind '.xlsx'")
        for kind in KINDS:
            assert all(s in message for s in kind.suffixes) and kind.name in message
    with pytest.raises(DecodeError, match="unknown file kind '\\(no suffix\\)'"):
        read_table(tmp_path / "run")


def test_a_matlab_file_from_elsewhere_reads_through_the_map(tmp_path: Path) -> None:
    t_ms = np.arange(10) * 25.0
    scipy.io.savemat(
        tmp_path / "f.mat",
        {"TIME": t_ms.reshape(-1, 1), "PRATE": np.sin(t_ms), "NOTE": "not a vector"},
    )
    cmap = ChannelMap.from_toml(
        '[time]\nparameter = "TIME"\nunit = "ms"\n'
        '[parameters.PRATE]\nchannel = "p_dps"\nfrom_unit = "radps"\n'
    )
    table = read_mat(tmp_path / "f.mat", channel_map=cmap)
    np.testing.assert_allclose(table.t_s, t_ms / 1000.0, rtol=1e-15)
    np.testing.assert_allclose(table.channel("p_dps"), np.degrees(np.sin(t_ms)), rtol=1e-15)


def _mat_error(tmp_path: Path, data: dict[str, object], cmap: ChannelMap | None) -> str:
    scipy.io.savemat(tmp_path / "bad.mat", data)
    with pytest.raises(DecodeError) as info:
        read_table(tmp_path / "bad.mat", cmap)
    return str(info.value)


def test_bad_matlab_files_are_refused_by_name(tmp_path: Path) -> None:
    t = np.arange(10) * 0.025
    cmap = ChannelMap.from_toml('[time]\nparameter = "T"\n[parameters.P]\nchannel = "p_dps"\n')
    assert "no parameter 'P' that the channel map" in _mat_error(tmp_path, {"T": t}, cmap)
    assert "bad.mat: P has 5 samples, T 10" in _mat_error(tmp_path, {"T": t, "P": t[:5]}, cmap)
    assert "no time parameter 'T' (s)" in _mat_error(tmp_path, {"t": t, "P": t}, cmap)
    assert "P is <U3 of shape" in _mat_error(tmp_path, {"T": t, "P": "abc"}, cmap)
    repeated = {"T": t[[0, 1, 1, 1, 1]], "P": t[:5]}  # the policy of every kind (intake)
    assert "data row 3, T = 0.025 s): more than 50%" in _mat_error(tmp_path, repeated, cmap)
    assert "bad.mat: no frames in the file" in _mat_error(tmp_path, {"T": t[:0], "P": t[:0]}, cmap)
    assert "name 'P' is not lower snake case; give a channel map" in _mat_error(
        tmp_path, {"t": t, "P": t}, None
    )
    for junk in (b"", b"not a mat file at all", b"x" * 300):
        (tmp_path / "junk.mat").write_bytes(junk)
        with pytest.raises(DecodeError, match="not a MATLAB file scipy can read"):
            read_table(tmp_path / "junk.mat")


def test_a_table_holds_one_channel_set() -> None:
    a, b = Schema.of(["alpha_deg"]), Schema.of(["q_dps"])
    with pytest.raises(DecodeError, match="a table holds one"):
        FrameTable.of([Frame(0.0, a, np.zeros(1)), Frame(0.1, b, np.zeros(1))], what="x")
    with pytest.raises(DecodeError, match="x: no frames"):
        FrameTable.of([], what="x")
