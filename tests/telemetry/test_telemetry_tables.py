"""CSV and Parquet files of frames: exact round trips, channel maps and their time parameter,
and named refusals."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from overplot.channels import Schema
from overplot.errors import DecodeError
from overplot.telemetry.channel_map import ChannelMap
from overplot.telemetry.frame import Frame
from overplot.telemetry.sources import open_writer, read_table
from overplot.telemetry.tables import CsvWriter, ParquetWriter

SCHEMA = Schema.of(["alpha_deg", "mach"])


def _frames() -> list[Frame]:
    rng = np.random.default_rng(3)
    values = rng.normal(size=(50, 2)) * 10.0 ** rng.integers(-30, 30, size=(50, 2))
    values[3, 0], values[4, 1], values[5, 0] = np.nan, -0.0, 5e-324
    return [Frame(k * 0.1 + 1e-9 * k, SCHEMA, values[k].copy()) for k in range(50)]


@pytest.mark.parametrize("suffix", [".csv", ".parquet", ".pq"])
def test_float64_round_trip_is_exact(tmp_path: Path, suffix: str) -> None:
    frames = _frames()
    path = tmp_path / f"run{suffix}"
    writer = open_writer(path, SCHEMA, frame_rate_hz=10.0)
    for frame in frames:
        writer.write(frame)
    writer.close()
    table = read_table(path)
    assert table.schema == SCHEMA and len(table) == len(frames)
    for sent, got in zip(frames, table.frames(), strict=True):
        assert got.same_sample(sent)
        assert np.array_equal(np.signbit(got.values), np.signbit(sent.values))


def test_float32_parquet_keeps_float32_values_exactly(tmp_path: Path) -> None:
    frames = [
        Frame(k * 0.025, SCHEMA, np.float32([0.1 * k, 0.3]).astype(np.float64)) for k in range(5)
    ]
    with ParquetWriter(
        tmp_path / "a.parquet", SCHEMA, values_dtype="float32", row_group_frames=2
    ) as w:
        for frame in frames:
            w.write(frame)
    assert pq.read_schema(tmp_path / "a.parquet").field("mach").type == pa.float32()
    got = list(read_table(tmp_path / "a.parquet").frames())
    assert all(a.same_sample(b) for a, b in zip(frames, got, strict=True))


def test_csv_text_is_plain(tmp_path: Path) -> None:
    out = io.StringIO()
    writer = CsvWriter(out, SCHEMA)
    writer.write(Frame(0.5, SCHEMA, np.array([0.1, np.nan])))
    writer.close()
    assert out.getvalue() == "t,alpha_deg,mach\n0.5,0.1,nan\n"


def test_a_channel_map_selects_and_converts_columns(tmp_path: Path) -> None:
    path = tmp_path / "export.csv"
    path.write_text("t,AOA,QBAR,NOTE\n0,0.01,2.0,x\n0.1,0.02,4.0,y\n")  # NOTE is not mapped
    cmap = ChannelMap.from_toml(
        '[parameters.AOA]\nchannel = "alpha_deg"\nfrom_unit = "rad"\n'
        '[parameters.QBAR]\nchannel = "qbar_psf"\nscale = 100.0\noffset = -1.0\n'
    )
    table = read_table(path, channel_map=cmap)
    assert table.schema.names == ("alpha_deg", "qbar_psf")
    assert table.values[:, 1].tolist() == [199.0, 399.0]
    np.testing.assert_allclose(table.values[:, 0], np.degrees([0.01, 0.02]), rtol=1e-15)


def test_the_maps_time_parameter_names_the_time_and_its_unit(tmp_path: Path) -> None:
    path = tmp_path / "export.csv"
    path.write_text(
        "# exported by the ground station\n# angles in radians, time in ms\n"
        "TIME,AOA,NZ\n1000,0.01,1.0\n1025,0.02,\n1050,-0.01,1.5\n"
    )
    cmap = ChannelMap.from_toml(
        '[time]\nparameter = "TIME"\nunit = "ms"\n'
        '[parameters.AOA]\nchannel = "alpha_deg"\nfrom_unit = "rad"\n'
        '[parameters.NZ]\nchannel = "nz_g"\nscale = -1.0\noffset = 0.25\n'
    )
    table = read_table(path, cmap)
    np.testing.assert_allclose(table.t_s, [1.0, 1.025, 1.05], rtol=1e-15)
    np.testing.assert_allclose(table.channel("alpha_deg"), np.degrees([0.01, 0.02, -0.01]))
    nz = table.channel("nz_g")
    assert nz[0] == -0.75 and np.isnan(nz[1]) and nz[2] == -1.25  # an empty cell is missing
    (tmp_path / "no_time.csv").write_text("t,AOA,NZ\n0,1,2\n")
    with pytest.raises(DecodeError) as info:
        read_table(tmp_path / "no_time.csv", cmap)
    message = str(info.value)
    assert message == (
        f"{tmp_path / 'no_time.csv'}: no time parameter 'TIME' (ms); the channel map "
        "<string> names it in [time]"
    )
    path.write_text("TIME,AOA,NZ\n0,1,2\n25,1,2\n25,1,2\n")  # a duplicate: dropped, counted
    table = read_table(path, cmap)
    assert table.t_s.tolist() == [0.0, 0.025]
    assert table.input.to_dict() == {"frames_read": 3, "rejected": {"time_not_increasing": 1}}
    assert table.input.first == "data row 3, TIME = 25.0 ms"


REFUSED = [
    ("x,alpha_deg\n0,1\n", "no time parameter 't' (s); a channel map's [time] names another"),
    ("t,alpha\n0,1\n", "'alpha' carries no known unit suffix"),
    ("t,alpha_deg\n", "no frames in the file"),
    (
        "t,alpha_deg\n0,1\n0,2\n-1,3\n",
        "3 frames read, 2 rejected (time_not_increasing 2; the "
        "first data row 2, t = 0.0 s): more than 50% of the file is unusable",
    ),
    (
        "t,alpha_deg\nnan,1\nnan,2\n0,3\n",
        "3 frames read, 2 rejected (bad_time 2; the first data row 1, t = nan s)",
    ),
    ("t,alpha_deg\n0,one\n", "invalid value 'one'"),
    ("t,alpha_deg\n0,1,2\n", "Expected 2 columns, got 3"),
    ("t,alpha_deg,alpha_deg\n0,1,2\n", "appears twice"),
]


@pytest.mark.parametrize(("text", "message"), REFUSED)
def test_bad_files_are_refused_by_name(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(DecodeError, match=None) as info:
        read_table(path)
    assert message in str(info.value) and str(path) in str(info.value)


def test_unknown_formats_and_non_numeric_parquet(tmp_path: Path) -> None:
    with pytest.raises(DecodeError) as info:
        read_table(tmp_path / "a.xlsx")
    assert str(info.value) == (
        f"{tmp_path / 'a.xlsx'}: unknown file kind '.xlsx'; the kinds known: CSV (.csv), "
        "Parquet (.parquet, .pq), MATLAB (.mat), Chapter 10 (.ch10, .c10)"
    )
    pq.write_table(pa.table({"t": [0.0], "alpha_deg": ["x"]}), tmp_path / "s.parquet")
    with pytest.raises(DecodeError, match="column 'alpha_deg' is string"):
        read_table(tmp_path / "s.parquet")


def test_writers_refuse_other_schemas_and_time_going_back() -> None:
    writer = CsvWriter(io.StringIO(), SCHEMA)
    writer.write(Frame(1.0, SCHEMA, np.zeros(2)))
    with pytest.raises(ValueError, match="not later"):
        writer.write(Frame(1.0, SCHEMA, np.zeros(2)))
    with pytest.raises(ValueError, match="not the writer's"):
        writer.write(Frame(2.0, Schema.of(["beta_deg"]), np.zeros(1)))
