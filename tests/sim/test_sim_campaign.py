"""The demo campaign (``overplot sim --campaign``): the simulator's transonic truth against its
closed form, by finite differences of the airframe; the files a campaign leaves; and the
short-period damping flown departing from the bank model's as Mach grows."""

import json
import tomllib
from dataclasses import replace
from importlib import resources
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from overplot.aircraft.model import FlightCondition
from overplot.aircraft.registry import linearize_aircraft, make_aircraft, trim_aircraft
from overplot.aircraft.transonic import DEMO_TRANSONIC, TransonicLaw
from overplot.analysis.quicklook import axis_modes
from overplot.bank.bank import ModelBank
from overplot.bank.build import build_bank
from overplot.bank.testpoints import load_cards
from overplot.channels import MANEUVER_QUIET_S, STANDARD_CHANNELS
from overplot.lti.simulate import simulate
from overplot.sim.campaign import CAMPAIGN_ALTITUDES_FT, CAMPAIGN_MACHS, NEXT_MACHS, point_name
from overplot.telemetry.sources import read_table
from overplot_command import overplot

CONSTANTS = json.loads(
    resources.files("overplot.aircraft").joinpath("data/f16_model_constants.json").read_text()
)
ROUNDED = CONSTANTS["mass_inertia"]["aerobench_rounded"]
CBAR_FT = float(CONSTANTS["geometry"]["cbar_ft"])
S_FT2 = float(CONSTANTS["geometry"]["S_ft2"])


@pytest.mark.parametrize("mach", [0.0, 0.3, 0.55, 0.6])
def test_the_truth_is_zero_at_and_below_its_onset(mach: float) -> None:
    assert DEMO_TRANSONIC.dx_ac(mach) == 0.0
    assert DEMO_TRANSONIC.dcmq(mach) == 0.0


@pytest.mark.parametrize("mach", [0.65, 0.75, 0.9, 0.95])
def test_the_truth_grows_as_the_square_past_its_onset(mach: float) -> None:
    law = DEMO_TRANSONIC
    s = (mach - law.onset_mach) / (law.full_mach - law.onset_mach)
    assert law.dx_ac(mach) == pytest.approx(law.dx_ac_at_full * s**2, rel=1e-12)
    assert law.dcmq(mach) == pytest.approx(law.dcmq_at_full * s**2, rel=1e-12)
    assert law.dx_ac(law.full_mach) == pytest.approx(law.dx_ac_at_full, rel=1e-12)


def test_a_law_that_ends_before_it_starts_is_refused() -> None:
    with pytest.raises(ValueError, match="full_mach"):
        TransonicLaw(onset_mach=0.9, full_mach=0.6)


@pytest.mark.parametrize("mach", [0.5, 0.9])
def test_the_airframes_pitch_derivatives_shift_by_the_law(mach: float) -> None:
    # Both airframes linearized (central differences) about the same state, the untouched
    # one's trim; the pitch equation's closed form, q_dot = qbar S cbar c7 Cm (the rounded
    # mass model), with the aerodynamic centre aft by dx: Cm += Cz dx, and Cmq shifted:
    # Cm += (cbar q / 2 vt) dCmq. Cz's own derivatives come from the untouched airframe's
    # nz_g = -rm qbar S Cz / g, so M_alpha and M_q shift by
    #   dM_alpha = -(cbar c7 g / rm) dx dnz/dalpha
    #   dM_q     = qbar S cbar c7 (cbar / 2 vt) dCmq - (cbar c7 g / rm) dx dnz/dq.
    base = make_aircraft("demo")
    truth = replace(base, transonic=DEMO_TRANSONIC)
    trim_point = trim_aircraft(base, FlightCondition(alt_ft=35_000.0, mach=mach))
    flown_mach = trim_point.outputs["mach"]  # the air-data Mach the law is of
    lin_base = linearize_aircraft(base, trim_point)
    lin_truth = linearize_aircraft(truth, trim_point)
    q_row, a_col, q_col = (lin_base.state_index(n) for n in ("q_radps", "alpha_rad", "q_radps"))
    nz = lin_base.output_index("nz_g")
    dA = lin_truth.A - lin_base.A
    if mach <= DEMO_TRANSONIC.onset_mach:
        assert np.array_equal(lin_truth.A, lin_base.A)
        assert np.array_equal(lin_truth.C, lin_base.C)
        return
    c7, g, rm = (float(ROUNDED[k]) for k in ("c7", "g_ft_s2", "rm_1_per_slug"))
    qs = trim_point.outputs["qbar_psf"] * S_FT2
    dx, dcmq = DEMO_TRANSONIC.dx_ac(flown_mach), DEMO_TRANSONIC.dcmq(flown_mach)
    transfer = CBAR_FT * c7 * g / rm
    expected_m_alpha = -transfer * dx * lin_base.C[nz, a_col]
    expected_m_q = qs * CBAR_FT * c7 * CBAR_FT / (2.0 * trim_point.state["vt_fps"]) * dcmq
    expected_m_q -= transfer * dx * lin_base.C[nz, q_col]
    assert expected_m_alpha < 0.0  # stiffer in pitch: the centre moved aft
    assert dA[q_row, a_col] == pytest.approx(expected_m_alpha, rel=1e-4)
    assert dA[q_row, q_col] == pytest.approx(expected_m_q, rel=1e-4)
    # Only the pitch equation changes: the forces and the lateral moments are the textbook's.
    others = [i for i in range(dA.shape[0]) if i != q_row]
    assert np.all(dA[others] == 0.0)


@pytest.mark.parametrize("extra", [(), ("--out", "x", "--udp", "127.0.0.1:5600")])
def test_a_campaign_needs_a_folder_alone(extra: tuple[str, ...], tmp_path: Path) -> None:
    done = overplot("sim", "--campaign", *extra, cwd=tmp_path)
    assert done.returncode != 0
    assert "--campaign flies its own test points into a folder" in done.stderr
    assert not (tmp_path / "x").exists()


@pytest.fixture(scope="module")
def campaign(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The demo campaign as ``overplot sim --campaign --fast`` writes it."""
    folder = tmp_path_factory.mktemp("campaign")
    done = overplot("sim", "--campaign", "--out", str(folder), "--fast")
    assert done.returncode == 0, done.stderr
    assert "10 test points flown (0 left out)" in done.stdout, done.stdout
    return folder


def test_the_campaign_file_names_its_flights_and_cards(campaign: Path) -> None:
    plan = tomllib.loads((campaign / "campaign.toml").read_text(encoding="utf-8"))
    cards = {p.name: p for p in load_cards(campaign / plan["campaign"]["cards"])}
    flown = {point_name(m, h) for h in CAMPAIGN_ALTITUDES_FT for m in CAMPAIGN_MACHS}
    planned = {point_name(m, h) for h in CAMPAIGN_ALTITUDES_FT for m in NEXT_MACHS}
    assert plan["campaign"]["trend_against"] == "mach"
    assert {f["testpoint"] for f in plan["flight"]} == flown
    assert {n["testpoint"] for n in plan["next"]} == planned
    assert set(cards) == flown | planned
    assert max(c.condition.mach or 0.0 for c in cards.values()) > max(CAMPAIGN_MACHS)
    for point in cards.values():
        assert (point.aircraft, point.drive, point.axes) == (
            "demo", "stick", ("longitudinal", "lateral")
        )  # fmt: skip
    for flight in plan["flight"]:
        path = campaign / flight["file"]
        assert path.is_file()
        assert set(STANDARD_CHANNELS) - set(pq.read_schema(path).names) <= {
            "canard_deg", "flap_deg", "strake_deg"  # surfaces the F-16 has not
        }  # fmt: skip
        truth = json.loads(path.with_name(path.stem + ".truth.json").read_text())
        assert truth["transonic"]["dx_ac_at_full"] == DEMO_TRANSONIC.dx_ac_at_full
        assert truth["condition"]["mach"] == cards[flight["testpoint"]].condition.mach


def _damping(campaign: Path, bank: ModelBank, testpoint: str) -> tuple[float, float]:
    """The short-period damping over the pitch maneuver (x29-fig6's doublets and rap, to
    their quiet end), flown and as the bank's stick-driven model predicts it driven by the
    same stick (one fit for both)."""
    table = read_table(campaign / "flights" / f"{testpoint}.parquet")
    truth = json.loads((campaign / "flights" / f"{testpoint}.truth.json").read_text())
    pitch = [m for m in truth["maneuvers"] if m["control"] == "stick_pitch_in"]
    start_s, end_s = pitch[0]["t_start"] - 0.5, pitch[-1]["t_end"] + MANEUVER_QUIET_S
    window = (table.t_s >= start_s) & (table.t_s < end_s)
    card = bank.cards(testpoint)["longitudinal"]
    stick = table.channel("stick_pitch_in")[window]
    u = (stick - card.trim["stick_pitch_in"]).reshape(-1, 1)
    linear = simulate(card.model, u, deadbands=card.deadbands).outputs
    q_linear = linear[:, card.model.outputs.index("q_dps")]
    modes = axis_modes(
        table.t_s[window],
        {"stick_pitch_in": stick},
        {"flight": {"q_dps": table.channel("q_dps")[window]}, "linear": {"q_dps": q_linear}},
        axis="pitch",
    ).modes
    return modes["flight"].zeta, modes["linear"].zeta


def test_the_flown_damping_departs_from_the_models_as_mach_grows(
    campaign: Path, tmp_path: Path
) -> None:
    bank_folder = tmp_path / "bank"
    build_bank(load_cards(campaign / "cards.toml"), bank_folder, workers=1)
    bank = ModelBank(bank_folder)
    for alt_ft in CAMPAIGN_ALTITUDES_FT:
        shortfall = {}  # the model's damping minus the flight's
        for mach in CAMPAIGN_MACHS:
            flown, predicted = _damping(campaign, bank, point_name(mach, alt_ft))
            shortfall[mach] = predicted - flown
        low, high = min(CAMPAIGN_MACHS), max(CAMPAIGN_MACHS)
        assert abs(shortfall[low]) < 0.05, shortfall  # below the onset: flight as predicted
        assert shortfall[high] > 0.07, shortfall  # Mach 0.9: clearly less damped than predicted
        past_onset = [shortfall[m] for m in CAMPAIGN_MACHS if m >= DEMO_TRANSONIC.onset_mach]
        assert past_onset == sorted(past_onset), shortfall  # and growing with Mach
