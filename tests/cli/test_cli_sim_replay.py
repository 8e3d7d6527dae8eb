"""`overplot sim` then `overplot replay`, as an engineer runs them after a flight."""

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
import scipy.io

from overplot_command import overplot

CARD = """
[[testpoint]]
name = "TP-DEMO"
aircraft = "demo"
vt_fps = 600
alt_ft = 10000
drive = "stick"
"""


@pytest.mark.parametrize("suffix", [".csv", ".parquet", ".ch10"])
def test_sim_then_replay_finds_the_rate_saturation_at_the_rap(tmp_path: Path, suffix: str) -> None:
    run = overplot("sim", "--script", "x29-fig6", "--out", f"run{suffix}", "--fast", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    truth = json.loads((tmp_path / "run.truth.json").read_text())
    assert truth["script"] == "x29-fig6" and truth["maneuvers"][-1]["kind"] == "rap"
    (tmp_path / "cards.toml").write_text(CARD)
    assert overplot("models", "build", "cards.toml", "--out", "bank", cwd=tmp_path).returncode == 0
    run = overplot(
        "replay",
        f"run{suffix}",
        "--models",
        "bank",
        "--testpoint",
        "TP-DEMO",
        "--metrics-json",
        "m.json",
        cwd=tmp_path,
    )
    assert run.returncode == 0, run.stderr
    metrics = json.loads((tmp_path / "m.json").read_text())
    assert {"testpoint", "init_t", "frames", "channels", "events"} <= set(metrics)
    assert metrics["testpoint"] == "TP-DEMO" and metrics["frames"] > 800
    for channel in ("alpha_deg", "q_dps", "nz_g", "beta_deg", "p_dps"):
        assert set(metrics["channels"][channel]) >= {"tic", "rms", "max_abs", "within_tolerance"}
    saturations = [e for e in metrics["events"] if e["kind"] == "rate_saturation"]
    # one a burst of the truth's at least two frames (40 Hz) long, each timed to a frame
    truth_rate = [s for s in truth["limits"] if s["kind"] == "rate"]
    bursts = [s for s in truth_rate if s["t_end"] - s["t_start"] >= 0.05]
    assert len(saturations) == len(bursts) >= 1
    for found, burst in zip(saturations, bursts, strict=True):
        assert found["channel"] == "elevator_deg"
        assert abs(found["t_start"] - burst["t_start"]) <= 0.03
        assert abs(found["t_end"] - burst["t_end"]) <= 0.03
    assert "rate_saturation" in run.stdout and "maneuver 2" in run.stdout


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("sim", "--script", "x29-fig6"), "say where the telemetry goes"),
        (("sim", "--script", "fig99", "--out", "x.csv"), "no script 'fig99'"),
        (("sim", "--udp", "localhost", "--fast"), "expected HOST:PORT, got 'localhost'"),
        (("replay", "missing.csv", "--models", "bank", "--testpoint", "X"), "no model bank here"),
        (("demo", "--aircraft", "f16", "--headless"), "the demo flies demo, x29like, not 'f16'"),
    ],
)
def test_bad_arguments_get_one_line(tmp_path: Path, args: tuple[str, ...], message: str) -> None:
    run = overplot(*args, cwd=tmp_path)
    assert run.returncode == 1 and message in run.stderr
    assert len(run.stderr.strip().splitlines()) == 1 and "Traceback" not in run.stderr


# -- a file from elsewhere: its own names, time in ms, radians, a sign of its own ------------
# The file's parameter for each of our channels, and the factor from ours to the file's.
FOREIGN = {
    "alpha_deg": ("AOA", math.pi / 180.0),
    "beta_deg": ("BETA_VANE", math.pi / 180.0),
    "p_dps": ("PRATE", math.pi / 180.0),
    "q_dps": ("QRATE", math.pi / 180.0),
    "r_dps": ("RRATE", math.pi / 180.0),
    "phi_deg": ("PHI", math.pi / 180.0),
    "nz_g": ("NZ", -1.0),  # the recorder's accelerometers read positive down and left
    "ny_g": ("NY", -1.0),
    "aileron_deg": ("DA_POS", math.pi / 180.0),
    "rudder_deg": ("DR_POS", math.pi / 180.0),
}
FOREIGN_UNIT = {"alpha_deg": "rad", "beta_deg": "rad", "phi_deg": "rad", "aileron_deg": "rad",
                "rudder_deg": "rad", "p_dps": "radps", "q_dps": "radps", "r_dps": "radps"}  # fmt: skip


def _foreign_map(channels: list[str]) -> str:
    lines = ['[time]\nparameter = "TIME"\nunit = "ms"\n\n[parameters]']
    for channel in channels:
        name, factor = FOREIGN.get(channel, (channel.upper(), 1.0))
        fields = [f'channel = "{channel}"']
        if channel in FOREIGN_UNIT:
            fields.append(f'from_unit = "{FOREIGN_UNIT[channel]}"')
        elif factor != 1.0:
            fields.append(f"scale = {1.0 / factor!r}")
        lines.append(f"{name} = {{ {', '.join(fields)} }}")
    return "\n".join(lines) + "\n"


def _foreign_columns(run_csv: Path) -> dict[str, list[float]]:
    """Our CSV (read with the csv module, not overplot) as the other recorder keeps it."""
    with run_csv.open(newline="") as handle:
        rows = list(csv.reader(handle))
    header, data = rows[0], [[float(v) for v in row] for row in rows[1:]]
    columns: dict[str, list[float]] = {"TIME": [1000.0 * row[0] for row in data]}
    for j, channel in enumerate(header[1:], start=1):
        name, factor = FOREIGN.get(channel, (channel.upper(), 1.0))
        columns[name] = [factor * row[j] for row in data]
    return columns


@pytest.fixture(scope="module")
def fig7(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder with the x29-fig7 flight as our CSV (run.csv), the same flight as the other
    recorder's CSV and MATLAB file (foreign.csv, foreign.mat) with its map, and a bank."""
    folder = tmp_path_factory.mktemp("fig7")
    run = overplot("sim", "--script", "x29-fig7", "--out", "run.csv", "--fast", cwd=folder)
    assert run.returncode == 0, run.stderr
    (folder / "cards.toml").write_text(CARD)
    assert overplot("models", "build", "cards.toml", "--out", "bank", cwd=folder).returncode == 0
    columns = _foreign_columns(folder / "run.csv")
    names = list(columns)
    lines = [",".join(names)] + [
        ",".join(repr(columns[n][k]) for n in names) for k in range(len(columns["TIME"]))
    ]
    (folder / "foreign.csv").write_text("\n".join(lines) + "\n")
    scipy.io.savemat(folder / "foreign.mat", {n: np.array(v) for n, v in columns.items()})
    header = (folder / "run.csv").read_text().split("\n", 1)[0].split(",")[1:]
    (folder / "foreign.toml").write_text(_foreign_map(header))
    return folder


def _close(a: object, b: object, path: str = "", *, rel: float = 1e-9) -> None:
    """Two JSON documents equal, numbers to ``rel`` (the unit conversions round), absolutely
    near zero (a correlation of 0.007 is good to 1e-6 of its range, not of itself)."""
    if isinstance(a, dict) and isinstance(b, dict):
        assert a.keys() == b.keys(), path
        for key in a:
            _close(a[key], b[key], f"{path}.{key}", rel=rel)
    elif isinstance(a, list) and isinstance(b, list):
        assert len(a) == len(b), path
        for k, (x, y) in enumerate(zip(a, b, strict=True)):
            _close(x, y, f"{path}[{k}]", rel=rel)
    elif isinstance(a, float) and isinstance(b, float):
        assert a == pytest.approx(b, rel=rel, abs=rel, nan_ok=True), path
    else:
        assert a == b, path


def test_replay_with_a_map_is_the_replay_of_our_own_file(fig7: Path) -> None:
    metrics = {}
    for name, extra in (("run.csv", ()), ("foreign.csv", ("--map", "foreign.toml"))):
        out = f"{name}.json"
        args = ("replay", name, "--models", "bank", "--testpoint", "TP-DEMO", *extra)
        run = overplot(*args, "--metrics-json", out, cwd=fig7)
        assert run.returncode == 0, run.stderr
        metrics[name] = json.loads((fig7 / out).read_text())
    assert metrics["run.csv"]["frames"] > 400 and metrics["run.csv"]["events"] is not None
    _close(metrics["foreign.csv"], metrics["run.csv"])
    run = overplot("replay", "foreign.csv", "--models", "bank", "--testpoint", "TP-DEMO", cwd=fig7)
    assert run.returncode == 1 and len(run.stderr.strip().splitlines()) == 1
    assert "no time parameter 't' (s)" in run.stderr


def test_identify_with_a_map_is_identify_on_our_own_file(fig7: Path) -> None:
    common = ("--models", "bank", "--testpoint", "TP-DEMO", "--axis", "lateral", "--json")
    direct = overplot("identify", "run.csv", *common, cwd=fig7)
    assert direct.returncode == 0, direct.stderr
    mapped = overplot("identify", "foreign.mat", "--map", "foreign.toml", *common, cwd=fig7)
    assert mapped.returncode == 0, mapped.stderr
    ours, theirs = json.loads(direct.stdout), json.loads(mapped.stdout)
    assert ours["converged"] and ours["frames"] > 100
    window = [r.removeprefix("run.csv") for r in ours["records"]]  # the same maneuver found
    assert window == [r.removeprefix("foreign.mat") for r in theirs["records"]]
    # the fit converges to a tolerance, and the bounds see the residuals' autocorrelation:
    # inputs that differ by round-off agree to far better than the estimates' own 2-sigma
    _close(
        {k: v for k, v in theirs.items() if k != "records"},
        {k: v for k, v in ours.items() if k != "records"},
        rel=1e-6,
    )


def test_an_unknown_file_kind_is_one_line(fig7: Path) -> None:
    (fig7 / "run.xlsx").write_text("")
    for command in ("replay", "identify"):
        run = overplot(command, "run.xlsx", "--models", "bank", "--testpoint", "TP-DEMO", cwd=fig7)
        assert run.returncode == 1 and len(run.stderr.strip().splitlines()) == 1
        assert "unknown file kind '.xlsx'; the kinds known: CSV (.csv)" in run.stderr
