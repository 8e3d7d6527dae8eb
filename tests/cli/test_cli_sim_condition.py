"""`overplot sim` at any condition: asked for (--vt or --mach, with --alt), or a model bank's
test point; at another frame rate where the aircraft allows it."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from conftest import DEMO_TP2
from overplot.analysis.windows import maneuver_windows
from overplot.bank.bank import ModelBank
from overplot.telemetry.sources import read_table
from overplot_command import overplot

# The trim holds the asked speed and height to a small fraction of a ft/s and a ft; the file
# carries float32 (7 digits).
VT_TOL_FPS = 0.05
ALT_TOL_FT = 0.5


def _flown(tmp_path: Path, *args: str) -> tuple[np.ndarray, dict[str, np.ndarray], dict]:
    run = overplot("sim", *args, "--fast", "--no-noise", "--out", "run.csv", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    table = read_table(tmp_path / "run.csv")
    truth = json.loads((tmp_path / "run.truth.json").read_text())
    return table.t_s, {c: table.channel(c) for c in table.schema.names}, truth


def test_a_light_aircraft_flies_the_lateral_doublets_at_its_own_speed(tmp_path: Path) -> None:
    # The scripts' own condition, 600 ft/s, is beyond a Cessna 172: it needs its own.
    t, y, truth = _flown(
        tmp_path, "--aircraft", "jsbsim:c172x", "--vt", "180", "--alt", "4000",
        "--script", "lateral-doublets",
    )  # fmt: skip
    assert y["vt_fps"][0] == pytest.approx(180.0, abs=VT_TOL_FPS)
    assert y["alt_ft"][0] == pytest.approx(4000.0, abs=ALT_TOL_FT)
    assert truth["condition"] == {"vt_fps": 180.0, "alt_ft": 4000.0}
    assert np.median(np.diff(t)) == pytest.approx(1 / 40)  # the default rate
    # Two maneuvers: the aileron (stick) doublet, then the rudder (pedal) doublet.
    windows = maneuver_windows(t, {c: y[c] for c in ("stick_roll_in", "pedal_in")})
    flown = [(m["t_start"], m["t_end"]) for m in truth["maneuvers"]]
    assert len(windows) == 2
    for (start, end), (t0, t1) in zip(windows, flown, strict=True):
        assert start < t0 and t1 < end
    # Stick right rolls right: the roll rate's first large excursion is positive.
    first = (t > flown[0][0]) & (t < flown[0][0] + 1.0)
    assert y["p_dps"][first].max() > 2.0 > -y["p_dps"][first].min()


def _vt_at_mach_fps(mach: float, alt_ft: float) -> float:
    # The 1976 U.S. Standard Atmosphere's troposphere, in closed form: T = 288.15 K - 6.5 K/km
    # H, a = sqrt(gamma R T), R = R*/M0 = 8314.32 / 28.9644 J/(kg K).
    temperature_k = 288.15 - 0.0065 * alt_ft * 0.3048
    return mach * math.sqrt(1.4 * 8314.32 / 28.9644 * temperature_k) / 0.3048


def test_a_mach_number_at_25_hz_flies_the_standard_atmospheres_speed(tmp_path: Path) -> None:
    t, y, truth = _flown(
        tmp_path, "--aircraft", "jsbsim:c172x", "--mach", "0.16", "--alt", "4000",
        "--rate-hz", "25", "--script", "lateral-doublets",
    )  # fmt: skip
    vt_fps = _vt_at_mach_fps(0.16, 4000.0)
    assert y["vt_fps"][0] == pytest.approx(vt_fps, abs=VT_TOL_FPS)
    assert truth["condition"]["vt_fps"] == pytest.approx(vt_fps, rel=1e-9)
    assert truth["condition"]["mach"] == 0.16
    # 25 Hz: a JSBSim step (1/120 s) does not divide 0.04 s; the adapter steps finer.
    assert np.diff(t) == pytest.approx(np.full(t.size - 1, 0.04))
    assert t.size == round(36.0 * 25) and truth["rate_hz"] == 25.0


def test_a_test_point_flies_its_cards_aircraft_and_condition(
    tmp_path: Path, demo_bank: ModelBank
) -> None:
    card = demo_bank.card(DEMO_TP2, demo_bank.axes(DEMO_TP2)[0])
    _, y, truth = _flown(
        tmp_path, "--models", str(demo_bank.folder), "--testpoint", DEMO_TP2,
        "--script", "x29-fig7",
    )  # fmt: skip
    assert truth["aircraft"] == card.provenance["aircraft"] == "demo"
    assert y["vt_fps"][0] == pytest.approx(card.condition["vt_fps"], abs=VT_TOL_FPS)
    assert y["alt_ft"][0] == pytest.approx(card.condition["alt_ft"], abs=ALT_TOL_FT)
    assert (card.condition["vt_fps"], card.condition["alt_ft"]) != (600.0, 10000.0)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--vt", "500", "--mach", "0.5", "--alt", "5000"), "give --vt FPS or --mach M, not both"),
        (("--rate-hz", "25",), "demo flies at its flight-control system's frame, 40 Hz"),
        (("--alt", "5000",), "--alt needs a speed"),
        (("--vt", "500",), "need an altitude"),
        (("--testpoint", "TP",), "needs both --models DIR and --testpoint NAME"),
        (("--models", "bank", "--testpoint", "TP", "--vt", "500"), "not both"),
        (("--vt", "500", "--alt", "1e9"), "alt_ft"),
    ],
)  # fmt: skip
def test_bad_combinations_get_one_line(tmp_path: Path, args: tuple[str, ...], message: str) -> None:
    run = overplot("sim", *args, "--out", "x.csv", "--fast", cwd=tmp_path)
    assert run.returncode == 1 and message in run.stderr, run.stderr
    assert len(run.stderr.strip().splitlines()) == 1 and "Traceback" not in run.stderr
    assert not (tmp_path / "x.csv").exists()  # refused before a file is opened
