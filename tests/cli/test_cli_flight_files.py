"""The committed flight files of an aircraft overplot has no model of, taken as a user takes
them (docs/identification.md, "A worked example").

The files (examples/flight/) are JSBSim's 737 flown by its own flight-control system, written
as a ground station writes them: its names, SI units, the aileron the other way round, noise,
a trim bias, a recorder paused between maneuvers. The starting model is the F-16's card at the
same condition. The truth is JSBSim's: the 737's own linearization (overplot's JSBSim
adapter) at the test point, computed here, not copied.

What the estimates must meet: their 2-sigma bounds plus a model-structure margin, stated
here once. The identification model is the four-state lateral (two-state short period) model
of the card, with the kinematic terms of the F-16's trim held; the flight is a nonlinear 6-DOF
737 whose surfaces the station samples at 25 Hz. Even with the instrument noise removed a
derivative's estimate then differs from the linearization (L_r by a third, N_p by its own
size: weak terms of their equations). The margin is in what matters to a prediction: a
derivative's error is tolerated when its term contributes less than ``STRUCTURE_MARGIN`` of
the largest term of its equation, both taken with the rms motion of the maneuvers flown.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from overplot.aircraft.derivatives import derivative, resolve
from overplot.aircraft.model import FlightCondition
from overplot.aircraft.registry import linearize_aircraft, make_aircraft, trim_aircraft
from overplot.analysis.airframe import AXES
from overplot.analysis.from_file import file_maneuvers
from overplot.lti.statespace import StateSpace
from overplot.telemetry.channel_map import ChannelMap
from overplot.telemetry.sources import read_table
from overplot_command import overplot

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "flight"
MAP = EXAMPLES / "gs737.toml"
TESTPOINT = "GS737-V425-H15900"
CONDITION = FlightCondition(alt_ft=15900.0, vt_fps=425.0)
STRUCTURE_MARGIN = 0.05
"""A derivative's error is within the model-structure margin when its term is below this
fraction of the largest term of its equation (rms over the maneuvers)."""
SIGNALS = {  # an equation's variable -> the record's channel and the factor to its unit
    "beta_rad": ("beta_deg", math.radians(1.0)),
    "phi_rad": ("phi_deg", math.radians(1.0)),
    "p_radps": ("p_dps", math.radians(1.0)),
    "r_radps": ("r_dps", math.radians(1.0)),
    "alpha_rad": ("alpha_deg", math.radians(1.0)),
    "q_radps": ("q_dps", math.radians(1.0)),
    "aileron_deg": ("aileron_deg", 1.0),
    "rudder_deg": ("rudder_deg", 1.0),
    "elevator_deg": ("elevator_deg", 1.0),
}


@pytest.fixture(scope="module")
def bank(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("bank737")
    run = overplot("models", "build", str(EXAMPLES / "cards.toml"), "--out", str(out))
    assert run.returncode == 0, run.stderr
    return out


@pytest.fixture(scope="module")
def linearization() -> StateSpace:
    """JSBSim's 737 linearized about JSBSim's own trim at the files' test point."""
    aircraft = make_aircraft("jsbsim:737")
    return linearize_aircraft(aircraft, trim_aircraft(aircraft, CONDITION))


def _rms_motion(path: Path, axis: str) -> dict[str, float]:
    """The rms of each equation variable over the file's maneuvers (perturbations from trim,
    in the equations' units), the maneuvers found as identify finds them."""
    found = file_maneuvers(read_table(path, ChannelMap.load(MAP)), AXES[axis])
    records = found.records(list(range(1, len(found.windows) + 1)))
    rms = {}
    for variable, (channel, factor) in SIGNALS.items():
        if channel in records[0].inputs:
            samples = np.concatenate([r.input(channel) for r in records])
        elif channel in records[0].outputs:
            samples = np.concatenate([r.output(channel) for r in records])
        else:
            continue
        rms[variable] = factor * float(np.sqrt(np.nanmean(samples**2)))
    return rms


def _assert_estimates_near_the_truth(
    estimates: dict[str, dict[str, float]], truth: StateSpace, rms: dict[str, float]
) -> None:
    terms: dict[str, list[float]] = {}  # equation -> each estimated term's rms size
    for name in estimates:
        row, col = resolve(name)
        terms.setdefault(row, []).append(abs(derivative(truth, name)) * rms[col])
    for name, found in estimates.items():
        row, col = resolve(name)
        margin = STRUCTURE_MARGIN * max(terms[row]) / rms[col]
        error = abs(found["value"] - derivative(truth, name))
        assert error < found["bound_2sigma"] + margin, (name, found, derivative(truth, name))


def _without_the_sign(tmp_path: Path) -> Path:
    """The map as a user first writes it: names and units right, the aileron's sign not."""
    first = tmp_path / "first.toml"
    text = MAP.read_text(encoding="utf-8")
    assert ", scale = -1.0 }" in text
    first.write_text(text.replace(", scale = -1.0 }", " }"), encoding="utf-8")
    return first


def test_inspect_finds_the_aileron_the_other_way_and_says_which_line_to_change(
    bank: Path, tmp_path: Path
) -> None:
    flight = str(EXAMPLES / "gs737-flight1.csv")
    card = ("--models", str(bank), "--testpoint", TESTPOINT)
    run = overplot("inspect", flight, "--map", str(_without_the_sign(tmp_path)), *card)
    assert run.returncode == 0, run.stderr
    assert "aileron_deg: the flight rolls the other way than the model: scale = -1" in run.stdout
    assert "parameter 'DA_POS'" in run.stdout
    assert "rudder_deg: agrees" in run.stdout
    # With the committed map the sign is right; what is left is the model's (the F-16's
    # control power is not the 737's), and inspect says so instead of blaming the map.
    fixed = overplot("inspect", flight, "--map", str(MAP), *card, "--json")
    assert fixed.returncode == 0, fixed.stderr
    summary = json.loads(fixed.stdout)
    (gap,) = summary["gaps"]  # the recorder paused 30 s between the two maneuvers
    assert gap["length_s"] == pytest.approx(30.0, abs=0.05)
    assert len(summary["maneuvers"]) == 2
    verdicts = {c["surface"]: c["verdict"] for c in summary["checks"]}
    assert verdicts["aileron_deg"] == "power" and verdicts["rudder_deg"] == "agrees"


def test_identified_on_one_flight_it_predicts_the_other_and_matches_the_737(
    bank: Path, linearization: StateSpace, tmp_path: Path
) -> None:
    flight1, flight2 = EXAMPLES / "gs737-flight1.csv", EXAMPLES / "gs737-flight2.parquet"
    card = tmp_path / "identified.json"
    run = overplot(
        "identify", str(flight1), "--map", str(MAP), "--models", str(bank), "--testpoint",
        TESTPOINT, "--maneuver", "all", "--check", str(flight2), "--out", str(card), "--json",
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    result = json.loads(run.stdout)
    assert result["converged"] and len(result["records"]) == 2
    for channel in ("beta_deg", "p_dps", "r_dps"):
        assert result["check"]["channels"][channel]["tic"] < 0.1, channel
    assert len(result["check"]["maneuvers"]) == 2
    # Both maneuvers were flown with separate aileron and rudder inputs, so the cross control
    # powers are determined and estimated (the F-16's L_dr is ten times the 737's).
    assert {"L_dr", "N_da"} <= set(result["estimates"])
    _assert_estimates_near_the_truth(
        result["estimates"], linearization, _rms_motion(flight1, "lateral")
    )
    assert card.is_file()


def test_the_short_period_from_the_pitch_file_matches_the_737(
    bank: Path, linearization: StateSpace
) -> None:
    pitch = EXAMPLES / "gs737-pitch.csv"
    run = overplot(
        "identify", str(pitch), "--map", str(MAP), "--models", str(bank), "--testpoint",
        TESTPOINT, "--axis", "longitudinal", "--maneuver", "all", "--json",
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    result = json.loads(run.stdout)
    assert result["converged"]
    assert set(result["estimates"]) == {"Z_alpha", "M_alpha", "M_q", "M_de"}
    _assert_estimates_near_the_truth(
        result["estimates"], linearization, _rms_motion(pitch, "short_period")
    )
