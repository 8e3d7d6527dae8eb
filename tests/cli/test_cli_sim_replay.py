"""`overplot sim` then `overplot replay`, as an engineer runs them after a flight."""

import json
import subprocess
import sys
from pathlib import Path

import pytest


def overplot(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "overplot.cli", *args],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=cwd,
    )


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
    truth_rate = [s for s in truth["limits"] if s["kind"] == "rate"]
    assert len(saturations) == 1 and saturations[0]["channel"] == "elevator_deg"
    assert (
        max(s["t_end"] for s in truth_rate)
        >= saturations[0]["t_start"]
        >= min(s["t_start"] for s in truth_rate) - 0.1
    )
    assert "rate_saturation" in run.stdout and "maneuver 2" in run.stdout


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("sim", "--script", "x29-fig6"), "say where the telemetry goes"),
        (("sim", "--script", "fig99", "--out", "x.csv"), "no script 'fig99'"),
        (("sim", "--udp", "localhost", "--fast"), "expected HOST:PORT, got 'localhost'"),
        (("replay", "missing.csv", "--models", "bank", "--testpoint", "X"), "no model bank here"),
    ],
)
def test_bad_arguments_get_one_line(tmp_path: Path, args: tuple[str, ...], message: str) -> None:
    run = overplot(*args, cwd=tmp_path)
    assert run.returncode == 1 and message in run.stderr
    assert len(run.stderr.strip().splitlines()) == 1 and "Traceback" not in run.stderr
