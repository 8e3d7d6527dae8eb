"""The example flight files (examples/flight): what their script makes, and what a ground
station's files are: its names, 25 Hz, a recorder paused between two maneuvers, its aileron the
other way round, which its channel map turns back into the 737's own sense."""

import csv
import importlib.util
import json
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pyarrow.parquet as pq
import pytest

from overplot.aircraft.model import FlightCondition
from overplot.aircraft.registry import linearize_aircraft, make_aircraft, trim_aircraft
from overplot.analysis.windows import maneuver_windows, time_gaps
from overplot.telemetry.channel_map import ChannelMap
from overplot.telemetry.sources import read_table

FOLDER = Path(__file__).parents[2] / "examples" / "flight"
LATERAL = ("gs737-flight1.csv", "gs737-flight2.parquet")
ALL = (*LATERAL, "gs737-pitch.csv")


@pytest.fixture(scope="module")
def script() -> ModuleType:
    spec = importlib.util.spec_from_file_location(
        "make_flight_files", FOLDER / "make_flight_files.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def remade(script: ModuleType, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("flight")
    script.make(out)
    return out


@pytest.fixture(scope="module")
def channel_map() -> ChannelMap:
    return ChannelMap.load(FOLDER / "gs737.toml")


def test_the_committed_files_are_what_the_script_makes(remade: Path) -> None:
    for name in ("gs737-flight1.csv", "gs737-pitch.csv", "gs737.truth.json"):
        assert (remade / name).read_bytes() == (FOLDER / name).read_bytes(), name
    # Parquet carries the writer's version in its metadata: compare the tables.
    assert pq.read_table(remade / LATERAL[1]).equals(pq.read_table(FOLDER / LATERAL[1]))
    for name in ALL:
        assert (FOLDER / name).stat().st_size < 300_000


def test_the_files_carry_the_stations_names_not_ours(channel_map: ChannelMap) -> None:
    with (FOLDER / "gs737-flight1.csv").open() as f:
        header = next(csv.reader(f))
    assert header[0] == "TIME" and "DA_POS" in header and "aileron_deg" not in header
    assert set(pq.read_schema(FOLDER / LATERAL[1]).names) == set(header)
    # The map names every parameter the file has, and the time.
    assert {e.parameter for e in channel_map.entries} == set(header) - {"TIME"}


@pytest.mark.parametrize("name", ALL)
def test_25_hz_with_a_30_s_gap_between_two_maneuvers(name: str, channel_map: ChannelMap) -> None:
    table = read_table(FOLDER / name, channel_map)
    t = table.t_s
    steps = np.diff(t)
    gaps = time_gaps(t)
    assert np.median(steps) == pytest.approx(0.04, abs=1e-6)
    lateral = name in LATERAL
    assert len(gaps) == (1 if lateral else 0)
    if lateral:
        ((before, after),) = gaps
        assert after - before == pytest.approx(30.0 + 0.04, abs=1e-6)  # 30 s of rows missing
    movers = ("aileron_deg", "rudder_deg") if lateral else ("elevator_deg",)
    windows = maneuver_windows(t, {c: table.channel(c) for c in movers})
    assert len(windows) == 2
    for start, end in windows:  # a few seconds of quiet trim before each maneuver
        segment_start = max([t[0], *(a for _, a in gaps if a <= start)])
        assert start - segment_start >= 3.0
        assert not any(start < a and b < end for a, b in gaps)


def _l_da_per_deg(t: np.ndarray, p_dps: np.ndarray, aileron_deg: np.ndarray) -> float:
    """The slope of the roll acceleration on the aileron over a doublet: the sign of L_da."""
    p_dot = np.gradient(p_dps, t)
    da = aileron_deg - aileron_deg[0]
    return float(np.polyfit(da, p_dot, 1)[0])


@pytest.mark.parametrize("name", LATERAL)
def test_the_map_turns_the_stations_aileron_into_the_737s(
    name: str, channel_map: ChannelMap
) -> None:
    # The truth: the 737's own linear model (overplot's JSBSim adapter), not the file.
    model = make_aircraft("jsbsim:737")
    linear = linearize_aircraft(model, trim_aircraft(model, FlightCondition(15900.0, 425.0)))
    l_da = linear.B[linear.states.index("p_radps"), linear.inputs.index("aileron_deg")]
    table = read_table(FOLDER / name, channel_map)
    t = table.t_s
    doublet = (t > t[0] + 4.5) & (t < t[0] + 7.5)  # the aileron doublet, from 5 s
    slope = _l_da_per_deg(t[doublet], table.channel("p_dps")[doublet],
                          table.channel("aileron_deg")[doublet])  # fmt: skip
    assert np.sign(slope) == np.sign(l_da) != 0
    # The file's own parameter is the other way round.
    bare = '[time]\nparameter = "TIME"\n[parameters]\nDA_POS = { channel = "aileron_deg" }\n'
    raw = read_table(FOLDER / name, ChannelMap.from_toml(bare))
    assert np.corrcoef(raw.channel("aileron_deg"), table.channel("aileron_deg"))[0, 1] < -0.99


def test_the_noise_and_bias_are_the_documented_ones(channel_map: ChannelMap) -> None:
    truth = json.loads((FOLDER / "gs737.truth.json").read_text())
    table = read_table(FOLDER / LATERAL[0], channel_map)
    quiet = table.t_s < table.t_s[0] + 4.0  # trimmed, the rates at zero
    for parameter, channel in (("P_BODY", "p_dps"), ("R_BODY", "r_dps")):
        values = table.channel(channel)[quiet]
        expected = truth["parameters"][parameter]
        assert np.std(values) == pytest.approx(expected["noise"], rel=0.25)
        assert np.mean(values) == pytest.approx(expected["bias"], abs=0.04)
