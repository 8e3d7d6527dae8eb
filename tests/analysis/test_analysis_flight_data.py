"""Bringing recorded flight data: MATLAB, CSV and Parquet files written from a simulator run
with a recorder's own parameter names, units (radians, rad/s, time in ms) and a sign of its
own, read through the telemetry readers with the one channel map, and the identification
from them, which must be the identification from the flight itself."""

from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
import scipy.io

from overplot.analysis.airframe import AXES
from overplot.analysis.estimate import Estimate
from overplot.analysis.outliers import despike
from overplot.analysis.output_error import estimate
from overplot.analysis.records import Record, record_from_table
from overplot.channels import Schema
from overplot.errors import ModelError
from overplot.lti.statespace import StateSpace
from overplot.sim.run import Flight
from overplot.telemetry.channel_map import ChannelMap
from overplot.telemetry.sources import read_table
from overplot.telemetry.tables import FrameTable

LATERAL = AXES["lateral"]
RAD_PER_DEG = np.pi / 180.0

# What a flight-test recorder might call the channels, and the factor to its units.
RECORDER = {
    "beta_deg": ("BETA_VANE", RAD_PER_DEG),
    "p_dps": ("PRATE", RAD_PER_DEG),
    "r_dps": ("RRATE", RAD_PER_DEG),
    "phi_deg": ("PHI", RAD_PER_DEG),
    "ny_g": ("NY", -1.0),  # its lateral accelerometer reads positive left
    "aileron_deg": ("DA_POS", RAD_PER_DEG),
    "rudder_deg": ("DR_POS", RAD_PER_DEG),
}
MAP_TOML = """
# time in milliseconds, angles and rates in radians
[time]
parameter = "TIME_MS"
unit = "ms"

[parameters]
BETA_VANE = { channel = "beta_deg", from_unit = "rad" }
PRATE = { channel = "p_dps", from_unit = "radps" }
RRATE = { channel = "r_dps", from_unit = "radps" }
PHI = { channel = "phi_deg", from_unit = "rad" }
NY = { channel = "ny_g", scale = -1.0 }
DA_POS = { channel = "aileron_deg", from_unit = "rad" }
DR_POS = { channel = "rudder_deg", from_unit = "rad" }
"""


def recorder_file(flight: Flight) -> dict[str, np.ndarray]:
    data = {"TIME_MS": 1000.0 * np.array([t for t, _ in flight.frames])}
    for channel, (param, per_unit) in RECORDER.items():
        data[param] = per_unit * np.array([v[channel] for _, v in flight.frames])
    data["ALT_UNUSED"] = np.array([v["alt_ft"] for _, v in flight.frames])  # not in the map
    return data


def write(data: dict[str, np.ndarray], path: Path) -> None:
    """The file as another tool would write it (scipy, pyarrow, text), not overplot's writers."""
    if path.suffix == ".mat":
        scipy.io.savemat(path, data)
    elif path.suffix == ".parquet":
        pq.write_table(pa.table(data), path)
    else:
        names = list(data)
        rows = np.column_stack([data[n] for n in names])
        lines = ["# recorded by a test", ",".join(names)]
        lines += [",".join(repr(float(v)) for v in row) for row in rows]
        path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def identify(model: StateSpace, record: Record) -> Estimate:
    record = despike(record).record
    return estimate(model, LATERAL.params, [record], outputs=LATERAL.estimation_outputs)


@pytest.mark.parametrize("suffix", [".mat", ".csv", ".parquet"])
def test_identification_from_a_recorder_file_is_the_flights(
    suffix: str,
    tmp_path: Path,
    fig7_noisy: Flight,
    lateral_wrong: StateSpace,
    fig7_identified: Estimate,
) -> None:
    path = tmp_path / f"flight{suffix}"
    write(recorder_file(fig7_noisy), path)
    map_path = tmp_path / "map.toml"
    map_path.write_text(MAP_TOML, encoding="utf-8")

    table = read_table(path, ChannelMap.load(map_path))
    assert set(table.schema.names) == set(RECORDER)
    assert table.t_s[1] - table.t_s[0] == pytest.approx(0.025)
    flown = np.array([v["ny_g"] for _, v in fig7_noisy.frames])
    np.testing.assert_array_equal(table.channel("ny_g"), flown)  # the sign undone exactly
    record = record_from_table(table, inputs=LATERAL.inputs, outputs=LATERAL.outputs)
    result = identify(lateral_wrong, record)
    direct = fig7_identified
    assert result.converged and result.excluded == direct.excluded
    for name in LATERAL.params:
        assert result.values[name] == pytest.approx(direct.values[name], rel=1e-6)
        assert result.std[name] == pytest.approx(direct.std[name], rel=1e-4)
    window = record_from_table(
        table, inputs=LATERAL.inputs, outputs=LATERAL.outputs, start_s=7.0, name="flight"
    )
    assert window.t_s[0] == pytest.approx(7.0) and window.frames == 200
    assert window.name == "flight 7-11.975 s"


def _table(t_s: np.ndarray) -> FrameTable:
    schema = Schema.of(["aileron_deg", "p_dps"])
    return FrameTable(schema, t_s, np.column_stack([np.zeros_like(t_s), np.sin(t_s)]))


def test_records_refuse_what_identification_cannot_use() -> None:
    t = np.arange(40) * 0.025
    jittery = t.copy()
    jittery[5] += 0.005
    with pytest.raises(ModelError, match="samples must be uniformly spaced"):
        record_from_table(_table(jittery), inputs=("aileron_deg",), outputs=("p_dps",))
    with pytest.raises(ModelError, match=r"f.mat: no channel 'r_dps' \(the data has aileron_deg"):
        record_from_table(_table(t), inputs=("aileron_deg",), outputs=("r_dps",), name="f.mat")
    with pytest.raises(ModelError, match="no samples between 5.0 and 6.0 s"):
        record_from_table(
            _table(t), inputs=("aileron_deg",), outputs=("p_dps",), start_s=5.0, end_s=6.0
        )
