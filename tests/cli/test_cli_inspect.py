"""``overplot inspect`` on a flight the simulator flew, written as a ground station would:
its own names, an aileron of the other sign, an aileron in radians, a gap, a jittery clock."""

import csv
import json
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from overplot.bank.bank import ModelBank
from overplot_command import overplot as run_overplot

from ..conftest import DEMO_TP1

# The ground station's names for the simulator's channels.
FOREIGN = {
    "t": "TIME", "beta_deg": "BETA", "p_dps": "ROLL_RATE", "r_dps": "YAW_RATE",
    "phi_deg": "BANK", "alpha_deg": "AOA", "q_dps": "PITCH_RATE", "elevator_deg": "DE",
    "aileron_deg": "DA", "rudder_deg": "DR", "stick_roll_in": "STK_LAT", "pedal_in": "PED",
    "stick_pitch_in": "STK_LON",
}  # fmt: skip


def overplot(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "HOME": str(cwd), "XDG_CACHE_HOME": str(cwd / "cache")}
    return run_overplot(*args, cwd=cwd, env=env)


@pytest.fixture(scope="module")
def flight(tmp_path_factory: pytest.TempPathFactory) -> dict[str, np.ndarray]:
    """The x29-fig7 lateral doublets, as the simulator wrote them (channels by name)."""
    out = tmp_path_factory.mktemp("flight")
    run = overplot("sim", "--aircraft", "demo", "--script", "x29-fig7", "--fast",
                   "--out", str(out / "x.csv"), cwd=out)  # fmt: skip
    assert run.returncode == 0, run.stderr
    with open(out / "x.csv", newline="") as text:
        rows = list(csv.reader(text))
    return {name: np.array([float(r[j]) for r in rows[1:]]) for j, name in enumerate(rows[0])}


def write_foreign(path: Path, flight: dict[str, np.ndarray], **change: np.ndarray) -> Path:
    """The flight under the ground station's names, some columns changed."""
    data = {FOREIGN[name]: change.get(name, flight[name]) for name in FOREIGN}
    with open(path, "w", newline="") as text:
        writer = csv.writer(text)
        writer.writerow(list(data))
        writer.writerows(zip(*(v.tolist() for v in data.values()), strict=True))
    return path


def write_map(path: Path, **fields: str) -> Path:
    """A map of the foreign names back to the channels; ``fields[channel]`` adds to its entry."""
    lines = ['[time]\nparameter = "TIME"\n']
    for channel, parameter in FOREIGN.items():
        if channel != "t":
            extra = f"\n{fields[channel]}" if channel in fields else ""
            lines.append(f'[parameters.{parameter}]\nchannel = "{channel}"{extra}\n')
    path.write_text("\n".join(lines))
    return path


def inspect_json(*args: str, cwd: Path) -> dict[str, object]:
    run = overplot("inspect", *args, "--json", cwd=cwd)
    assert run.returncode == 0, run.stderr
    data: dict[str, object] = json.loads(run.stdout)
    return data


def test_an_aileron_of_the_other_sign_is_the_map_line_to_change(
    flight: dict[str, np.ndarray], demo_bank: ModelBank, tmp_path: Path
) -> None:
    data = write_foreign(tmp_path / "gs.csv", flight)
    cmap = write_map(tmp_path / "gs.toml", aileron_deg="scale = -1")
    run = overplot("inspect", str(data), "--map", str(cmap), "--models", str(demo_bank.folder),
                   "--testpoint", DEMO_TP1, cwd=tmp_path)  # fmt: skip
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert "aileron_deg: the flight rolls the other way than the model: scale = -1" in lines
    line = cmap.read_text().splitlines().index("[parameters.DA]") + 1
    assert f"  fix: {cmap} line {line} (parameter 'DA'): scale = 1 (it is -1)" in lines
    assert any(x.startswith("rudder_deg: agrees with the model's N_dr") for x in lines)
    assert "DA" in run.stdout and "-> aileron_deg" in run.stdout


def test_an_aileron_in_radians_labelled_degrees_is_the_unit_line(
    flight: dict[str, np.ndarray], demo_bank: ModelBank, tmp_path: Path
) -> None:
    data = write_foreign(tmp_path / "gs.csv", flight, aileron_deg=np.radians(flight["aileron_deg"]))
    cmap = write_map(tmp_path / "gs.toml")
    summary = inspect_json(str(data), "--map", str(cmap), "--models", str(demo_bank.folder),
                           "--testpoint", DEMO_TP1, cwd=tmp_path)  # fmt: skip
    checks = {c["surface"]: c for c in summary["checks"]}  # type: ignore[union-attr,index]
    aileron = checks["aileron_deg"]
    assert aileron["verdict"] == "unit" and 'from_unit = "rad" is missing' in aileron["line"]
    assert aileron["map_fix"].endswith(': from_unit = "rad"')
    assert aileron["ratio"] == pytest.approx(math.degrees(1), rel=0.25)
    assert checks["rudder_deg"]["verdict"] == "agrees"
    # With the unit given, it agrees.
    fixed = write_map(tmp_path / "fixed.toml", aileron_deg='from_unit = "rad"')
    summary = inspect_json(str(data), "--map", str(fixed), "--models", str(demo_bank.folder),
                           "--testpoint", DEMO_TP1, cwd=tmp_path)  # fmt: skip
    verdicts = {c["surface"]: c["verdict"] for c in summary["checks"]}  # type: ignore[union-attr,index]
    assert verdicts["aileron_deg"] == "agrees"


def test_a_gap_and_a_jittery_clock_are_reported_with_their_times(
    flight: dict[str, np.ndarray], tmp_path: Path
) -> None:
    t = flight["t"].copy()
    period = float(np.median(np.diff(t)))
    late = int(np.searchsorted(t, 8.0))
    t[late] += 0.1 * period  # one sample 10 % of a period late
    keep = (t < 4.0) | (t >= 6.0)  # a gap: the recorder paused for 2 s
    columns = {name: values[keep] for name, values in flight.items()}
    columns["t"] = t[keep]
    data = write_foreign(tmp_path / "gap.csv", columns, **columns)
    summary = inspect_json(str(data), "--map", str(write_map(tmp_path / "m.toml")), cwd=tmp_path)
    before, after = float(t[t < 4.0][-1]), float(t[t >= 6.0][0])
    assert summary["gaps"] == [{"from_s": before, "to_s": after, "length_s": after - before}]
    assert summary["jitter_pct"] == pytest.approx(10.0, rel=1e-6)
    assert summary["jitter_at_s"] in (float(t[late]), float(t[late + 1]))
    assert summary["rate_hz"] == pytest.approx(1 / period)
    assert summary["span_s"] == [float(t[0]), float(t[-1])]
    for m in summary["maneuvers"]:  # type: ignore[union-attr]
        # no maneuver spans the gap: each ends a period after its segment's last sample at most
        assert m["end_s"] <= before + period + 1e-9 or m["start_s"] >= after  # type: ignore[index]
    run = overplot("inspect", str(data), "--map", str(tmp_path / "m.toml"), cwd=tmp_path)
    assert f"gaps: 1: {before:.6g} to {after:.6g} s" in run.stdout
    assert "clock jitter: 10.00 % of the period" in run.stdout


def test_the_json_has_every_field(flight: dict[str, np.ndarray], tmp_path: Path) -> None:
    data = write_foreign(tmp_path / "gs.csv", flight)
    summary = inspect_json(str(data), "--map", str(write_map(tmp_path / "m.toml")), cwd=tmp_path)
    assert {"file", "kind", "parameters", "samples", "period_s", "rate_hz", "span_s", "gaps",
            "jitter_pct", "input", "channels", "maneuvers", "chapter10", "checks"} <= set(summary)  # fmt: skip
    parameters = {p["name"]: p for p in summary["parameters"]}  # type: ignore[union-attr,index]
    assert parameters["TIME"]["role"] == "time"
    assert parameters["DA"] == {"name": "DA", "role": "mapped", "channel": "aileron_deg"}
    channels = summary["channels"]
    assert isinstance(channels, dict)
    assert channels["aileron_deg"] == {"min": float(flight["aileron_deg"].min()),
                                       "max": float(flight["aileron_deg"].max()), "unit": "deg"}  # fmt: skip
    (maneuver,) = summary["maneuvers"]  # type: ignore[misc]
    assert {"aileron_deg", "rudder_deg", "stick_roll_in", "pedal_in"} <= set(maneuver["moved"])
    assert "stick_pitch_in" not in maneuver["moved"]  # the pitch stick stayed at trim


def test_without_a_map_foreign_names_are_listed_and_a_map_asked_for(
    flight: dict[str, np.ndarray], tmp_path: Path
) -> None:
    data = write_foreign(tmp_path / "gs.csv", flight)
    summary = inspect_json(str(data), cwd=tmp_path)
    assert [p["name"] for p in summary["parameters"]] == list(FOREIGN.values())  # type: ignore[union-attr,index]
    assert "channel map" in str(summary["problem"])


def test_a_bad_map_or_file_is_one_line(tmp_path: Path) -> None:
    (tmp_path / "bad.toml").write_text('[parameters.DA]\nchannel = "aileron"\n')
    (tmp_path / "x.csv").write_text("t,p_dps\n0,1\n")
    for args in (["x.csv", "--map", "bad.toml"], ["nothing.csv"], ["x.txt"]):
        (tmp_path / "x.txt").write_text("?")
        run = overplot("inspect", *args, cwd=tmp_path)
        assert run.returncode == 1 and run.stdout == ""
        assert len(run.stderr.strip().splitlines()) == 1 and run.stderr.startswith("overplot: ")


def test_every_file_kind_lists_the_same_parameters(
    flight: dict[str, np.ndarray], tmp_path: Path
) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq
    import scipy.io

    columns = {FOREIGN[name]: flight[name] for name in FOREIGN}
    pq.write_table(pa.table(columns), tmp_path / "gs.parquet")
    scipy.io.savemat(tmp_path / "gs.mat", {k: v.reshape(-1, 1) for k, v in columns.items()})
    cmap = str(write_map(tmp_path / "m.toml"))
    csv_summary = inspect_json(str(write_foreign(tmp_path / "gs.csv", flight)), "--map", cmap,
                               cwd=tmp_path)  # fmt: skip
    for name in ("gs.parquet", "gs.mat"):
        summary = inspect_json(str(tmp_path / name), "--map", cmap, cwd=tmp_path)
        assert summary["parameters"] == csv_summary["parameters"]
        assert summary["channels"] == csv_summary["channels"]
        assert summary["maneuvers"] == csv_summary["maneuvers"]
