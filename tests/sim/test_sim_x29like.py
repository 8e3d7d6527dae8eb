"""The paper's maneuvers on the x29like (issue 20): ``overplot sim --aircraft x29like`` carries
the canard, flaperon and strake flap, and its flight replayed through the engine shows Fig. 6's
reading: the doublets inside every limit and predicted to Theil's U < 0.05, the rap saturating
the canard's rate (the slowest actuator), found and named, with what the model demanded."""

import json
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from overplot.bank.build import build_testpoint
from overplot.bank.testpoints import parse_cards
from overplot.channels import STANDARD_CHANNELS, SURFACES
from overplot.compare.replay import ManeuverResult, replay
from overplot.compare.saturation import DEMAND_KINDS
from overplot.fcs.demo import FLIGHT_CONTROL_SYSTEMS, X29LIKE_FCS
from overplot.sim.flight import TELEMETRY_CHANNELS
from overplot.sim.pilot import script
from overplot.sim.run import aircraft_channels, fly
from overplot.telemetry.sources import open_frames
from overplot_command import overplot

PITCH = ("canard_deg", "flap_deg", "strake_deg")
RAP_S = 18.0  # x29-fig6's rap (sim.pilot)


def theil_u(measured: np.ndarray, predicted: np.ndarray) -> float:
    """Theil's inequality coefficient (Theil 1961), independent of compare.metrics."""
    rms = lambda v: float(np.sqrt(np.mean(v**2)))  # noqa: E731
    return rms(measured - predicted) / (rms(measured) + rms(predicted))


def test_the_telemetry_carries_the_surfaces_of_the_aircraft_flown() -> None:
    for name, fcs in FLIGHT_CONTROL_SYSTEMS.items():
        channels = aircraft_channels(name)
        assert {c for c in channels if c in SURFACES} == set(fcs.surfaces)
        assert set(channels) - set(SURFACES) == set(STANDARD_CHANNELS) - set(SURFACES)
    assert aircraft_channels("demo") == TELEMETRY_CHANNELS
    assert "elevator_deg" not in aircraft_channels("x29like")


def test_the_demo_scripts_ask_the_x29like_what_they_ask_the_demo() -> None:
    """The scripts are the demo's, in inches: the x29like's stick shaping is the demo's, so an
    inch is the same pitch-rate command on both (no rescaling of the paper's maneuvers)."""
    demo = FLIGHT_CONTROL_SYSTEMS["demo"].pitch
    pitch = X29LIKE_FCS.pitch
    assert (pitch.stick_deadband_in, pitch.stick_gain_dps_per_in, pitch.prefilter_tau_s) == (
        demo.stick_deadband_in,
        demo.stick_gain_dps_per_in,
        demo.prefilter_tau_s,
    )


@pytest.fixture(scope="module")
def cards() -> dict:
    text = resources.files("overplot").joinpath("cards/x29like.toml").read_text(encoding="utf-8")
    point = parse_cards(text)[0]  # X29-TP1, x29-fig6's condition (600 ft/s, 10,000 ft)
    flown = script("x29-fig6")
    assert (point.condition.vt_fps, point.condition.alt_ft) == (flown.vt_fps, flown.alt_ft)
    return {card.axis: card for card in build_testpoint(point)}


@pytest.fixture(scope="module")
def fig6(tmp_path_factory: pytest.TempPathFactory, cards: dict):
    """``overplot sim --aircraft x29like --script x29-fig6`` to a file, its truth, and the
    file replayed through the engine: each maneuver as it ended."""
    folder = tmp_path_factory.mktemp("x29-fig6")
    run = overplot(
        "sim", "--aircraft", "x29like", "--script", "x29-fig6", "--out", "run.csv", "--fast",
        cwd=folder, timeout_s=600,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    truth = json.loads((folder / "run.truth.json").read_text())
    maneuvers: list[ManeuverResult] = []
    replay(open_frames(folder / "run.csv"), cards, on_maneuver=maneuvers.append)
    return Path(folder / "run.csv"), truth, maneuvers


def test_the_file_carries_the_three_pitch_surfaces(fig6) -> None:
    path, _, _ = fig6
    header = path.read_text().splitlines()[0]
    for surface in PITCH:
        assert surface in header
    assert "elevator_deg" not in header


def test_the_rap_and_only_the_rap_puts_the_canard_on_its_rate_limit(fig6) -> None:
    _, truth, _ = fig6
    assert truth["aircraft"] == "x29like" and truth["limits"]
    for span in truth["limits"]:
        assert (span["surface"], span["kind"]) == ("canard_deg", "rate")
        assert RAP_S <= span["t_start"] < RAP_S + 1.0


def test_the_doublets_stay_inside_the_limits_and_are_predicted(fig6) -> None:
    _, _, maneuvers = fig6
    doublets = [m for m in maneuvers if m.maneuver.t_end is not None and m.maneuver.t_end < RAP_S]
    assert len(doublets) == 1  # the four doublets, closer than a quiet spell: one maneuver
    (result,) = doublets
    assert result.events == []
    frames = [p for p in result.paired if p.maneuver == result.maneuver.number]
    for channel in ("q_dps", "alpha_deg", "nz_g", *PITCH):
        measured = np.array([p.flight[channel] for p in frames])
        predicted = np.array([p.predicted["linear"][channel] for p in frames])
        assert np.max(np.abs(measured)) > 0.1, channel  # the doublets moved it
        u = theil_u(measured, predicted)
        assert u < 0.05, f"{channel}: Theil's U {u:.3f}"


def test_the_raps_rate_saturation_is_found_on_the_canard_with_its_demand(fig6) -> None:
    _, truth, maneuvers = fig6
    (rap,) = [m for m in maneuvers if m.maneuver.t_start >= RAP_S - 0.5]
    saturations = [e for e in rap.events if e.kind == "rate_saturation"]
    assert saturations and {e.channel for e in saturations} == {"canard_deg"}
    # the truth's span on the limit, at least two frames long, found to a frame
    (limited,) = [s for s in truth["limits"] if s["t_end"] - s["t_start"] >= 0.05]
    assert any(
        e.t_start <= limited["t_start"] + 0.03 and (e.t_end or 0.0) >= limited["t_end"] - 0.03
        for e in saturations
    )
    demands = [e for e in rap.events if e.kind in DEMAND_KINDS]
    assert demands and {(e.kind, e.channel) for e in demands} == {("demanded_rate", "canard_deg")}
    limit = X29LIKE_FCS.actuators["canard_deg"].rate_limit_dps
    for event in demands:
        assert event.detail.startswith("canard: the linear model demanded")
        demanded = float(event.detail.split("demanded ")[1].split()[0])
        assert demanded > limit  # past the limit the measured canard sat on


def test_x29_fig7_is_lateral_and_stays_inside_the_limits() -> None:
    flight = fly(script("x29-fig7"), aircraft="x29like", instrumented=False)
    assert flight.truth["limits"] == []
    pitch = np.array([[v[s] for s in PITCH] for _, v in flight.frames])
    assert np.ptp(pitch, axis=0).max() < 0.5  # the pitch surfaces barely move
    assert np.ptp([v["aileron_deg"] for _, v in flight.frames]) > 1.0
