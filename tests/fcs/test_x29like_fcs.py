"""The x29like's flight-control system: three pitch effectors ganged in the one description.
Its augmented model's order from the description in closed form, the nonlinear closed loop
against the linear prediction on a small doublet, and the rap saturating the canard first."""

import re

import numpy as np
import pytest

from overplot.aircraft.model import FlightCondition
from overplot.aircraft.registry import make_aircraft, trim_aircraft
from overplot.bank.build import build_testpoint
from overplot.bank.testpoints import parse_cards
from overplot.fcs.closed_loop import ClosedLoopAircraft
from overplot.fcs.demo import DEMO_FCS, X29LIKE_FCS, flight_control_system
from overplot.fcs.hardware import limits_reached
from overplot.lti.simulate import simulate

FCS = X29LIKE_FCS
NEUTRAL = {"stick_pitch_in": 0.0, "stick_roll_in": 0.0, "pedal_in": 0.0}
EFFECTORS = ("canard_deg", "flap_deg", "strake_deg")


def theil_u(measured: np.ndarray, predicted: np.ndarray) -> float:
    """Theil's inequality coefficient (Theil 1961; methods.md)."""
    rms = lambda v: float(np.sqrt(np.mean(v**2)))  # noqa: E731
    return rms(measured - predicted) / (rms(measured) + rms(predicted))


@pytest.fixture(scope="module")
def card():
    text = ('[[testpoint]]\nname = "X"\naircraft = "x29like"\nvt_fps = 600\nalt_ft = 10000\n'
            'drive = "stick"\naxes = ["longitudinal"]\n')  # fmt: skip
    (built,) = build_testpoint(parse_cards(text)[0])
    return built


@pytest.fixture(scope="module")
def trimmed():
    aircraft = make_aircraft("x29like")
    return aircraft, trim_aircraft(aircraft, FlightCondition(vt_fps=600.0, alt_ft=10000.0))


def test_the_description_gangs_three_effectors_and_the_demo_one() -> None:
    assert flight_control_system("x29like") is FCS
    assert FCS.pitch_surfaces == EFFECTORS
    assert DEMO_FCS.pitch_surfaces == ("elevator_deg",)
    rates = {s: FCS.actuators[s].rate_limit_dps for s in EFFECTORS}
    assert min(rates, key=rates.__getitem__) == "canard_deg"  # the slowest of the three


def test_the_stick_driven_model_has_the_descriptions_states_every_one_named(card) -> None:
    """The order from the description alone: airframe 4, a second-order actuator per
    effector, each pitch sensor's lag and anti-aliasing filter, two states per notch, the
    prefilter, the integrator, a frame of computation delay per effector and, the 10 ms
    transport delay being under a frame, one state per effector command."""
    sensors = [FCS.sensors[c] for c in ("q_dps", "alpha_deg", "nz_g")]
    expected = (4 + 2 * 3 + sum((s.tau_s > 0) + s.antialias_order for s in sensors)
                + 2 * sum(len(n) for n in FCS.pitch.notches.values()) + 1 + 1
                + 3 * FCS.computation_frames + 3)  # fmt: skip
    model = card.model
    assert model.order == expected == 43
    assert len(set(model.states)) == model.order and all(model.states)
    assert model.inputs == ("stick_pitch_in",)
    for surface in EFFECTORS:
        stem = surface.removesuffix("_deg")
        assert {surface, f"{stem}_rate_dps"} <= set(model.outputs)
        assert {f"{stem}_actuator.position", f"{stem}_actuator.rate"} <= set(model.states)
    # The provenance accounts for every state, by source.
    sources = card.provenance["states"]
    assert sources.startswith(f"{model.order} states: ")
    counts = [int(n) for n in re.findall(r"\b(\d+) \(", sources.split(": ", 1)[1])]
    assert sum(counts) == model.order
    assert all(state in sources for state in model.states)
    radii = np.sort(np.abs(model.poles()))  # stable, but for the neutral mode at z = 1
    assert radii[-1] == pytest.approx(1.0, abs=1e-9) and radii[-2] < 0.9999


def fly(trimmed, stick: np.ndarray, on_fine_step=None):
    aircraft, point = trimmed

    class Loop(ClosedLoopAircraft):
        def after_fine_step(self) -> None:
            if on_fine_step:
                on_fine_step(self)

    loop = Loop(aircraft, FCS, point)
    frames = []
    for s in stick:
        values = loop.true_outputs()
        values.update({n: loop.actuator_state[i][0] for i, n in enumerate(loop.surfaces)})
        frames.append(values)
        loop.advance_frame({**NEUTRAL, "stick_pitch_in": float(s)})
    return frames


def test_the_linear_model_predicts_the_nonlinear_closed_loop_on_a_small_doublet(
    trimmed, card
) -> None:
    stick = np.zeros(320)  # 8 s
    stick[40:60], stick[60:80] = 0.5, -0.5  # a half-inch doublet of 1 s
    reached: list[str] = []

    def note(loop: ClosedLoopAircraft) -> None:
        for i, surface in enumerate(loop.surfaces):
            if any(limits_reached(loop.fcs.actuators[surface], *loop.actuator_state[i])):
                reached.append(surface)

    flown = fly(trimmed, stick, note)
    assert reached == []  # inside every limit
    predicted = simulate(card.model, stick[:, None], deadbands=card.deadbands).outputs
    for channel in ("q_dps", "alpha_deg", "nz_g", *EFFECTORS):
        measured = np.array([f[channel] for f in flown]) - card.trim[channel]
        assert np.max(np.abs(measured)) > 0.1, channel  # the doublet did move it
        u = theil_u(measured, predicted[:, card.model.output_index(channel)])
        assert u < 0.05, f"{channel}: Theil's U {u:.3f}"


def test_a_stick_rap_saturates_the_canards_rate_first(trimmed) -> None:
    stick = np.zeros(80)
    stick[8:12] = 3.0  # 3 in for 0.1 s
    first: dict[str, float] = {}

    def note(loop: ClosedLoopAircraft) -> None:
        for i, surface in enumerate(loop.surfaces):
            on_rate, _ = limits_reached(loop.fcs.actuators[surface], *loop.actuator_state[i])
            if on_rate:
                first.setdefault(surface, loop.t_s)

    fly(trimmed, stick, note)
    assert "canard_deg" in first
    assert first["canard_deg"] == min(first.values())
