"""The flight-control hardware and computer against closed forms."""

import math

import numpy as np
import pytest

from overplot.errors import TrimError
from overplot.fcs.computer import FlightComputer, equilibrium_state
from overplot.fcs.demo import DEMO_FCS, flight_control_system
from overplot.fcs.description import Actuator
from overplot.fcs.hardware import actuator_derivative, clamp_actuator, limits_reached
from overplot.fcs.laws import pitch_law
from overplot.lti.deadband import deadband
from overplot.lti.simulate import simulate
from overplot.lti.statespace import StateSpace

ACT = Actuator(wn_radps=40.0, zeta=0.7, rate_limit_dps=60.0, min_deg=-25.0, max_deg=25.0)


def integrate(command_deg: float, seconds: float, h: float = 1e-4, start: float = 0.0):
    position, rate, history = start, 0.0, []
    for _ in range(round(seconds / h)):
        dp, dr = actuator_derivative(ACT, position, rate, command_deg)
        position, rate = clamp_actuator(ACT, position + h * dp, rate + h * dr)
        history.append((position, rate))
    return np.array(history)


def test_small_step_follows_the_linear_second_order_response() -> None:
    # 0.5 deg: peak rate wn * 0.5 * exp(...) ~ 13 deg/s, far from the limit; closed form of
    # an underdamped second-order step.
    history = integrate(0.5, 0.3, h=1e-5)  # forward Euler: error of order h
    t = (np.arange(history.shape[0]) + 1) * 1e-5
    wd = ACT.wn_radps * math.sqrt(1 - ACT.zeta**2)
    phase = math.acos(ACT.zeta)
    exact = 0.5 * (
        1
        - np.exp(-ACT.zeta * ACT.wn_radps * t) * np.sin(wd * t + phase) / math.sqrt(1 - ACT.zeta**2)
    )
    np.testing.assert_allclose(history[:, 0], exact, atol=2e-4)


def test_large_step_ramps_at_the_rate_limit() -> None:
    history = integrate(20.0, 0.6)
    rate = history[:, 1]
    assert np.max(np.abs(rate)) == pytest.approx(60.0)
    # While on the limit the position is a straight line of slope 60 deg/s.
    on = np.flatnonzero(np.abs(rate) >= 60.0 - 1e-9)
    slope = (history[on[-1], 0] - history[on[0], 0]) / ((on[-1] - on[0]) * 1e-4)
    assert slope == pytest.approx(60.0, rel=1e-6)
    assert history[-1, 0] == pytest.approx(20.0, abs=0.05)
    assert limits_reached(ACT, history[on[0], 0], history[on[0], 1]) == (True, False)


def test_position_limit_stops_the_surface() -> None:
    history = integrate(40.0, 1.5)
    assert np.max(history[:, 0]) == 25.0
    assert history[-1, 1] == 0.0
    assert limits_reached(ACT, 25.0, 0.0) == (False, True)


def test_equilibrium_state_holds_the_trim() -> None:
    law = pitch_law(DEMO_FCS)
    u = np.array([0.0, 0.0, 2.0, 1.0])  # stick, q, alpha, nz (filtered)
    x = equilibrium_state(law, u, np.array([1.5]))
    np.testing.assert_allclose(law.A @ x + law.B @ u, x, atol=1e-12)
    np.testing.assert_allclose(law.C @ x + law.D @ u, [1.5], atol=1e-12)


def test_a_law_without_integrator_cannot_hold_an_arbitrary_trim() -> None:
    law = StateSpace([[0.5]], [[1.0]], [[1.0]], [[0.0]], states=["x"], inputs=["u_deg"],
                     outputs=["y_deg"], dt_s=0.025)  # fmt: skip
    with pytest.raises(TrimError, match="no equilibrium at this trim"):
        equilibrium_state(law, np.array([1.0]), np.array([5.0]))


def test_flight_computer_steps_the_linear_law_through_the_deadband() -> None:
    computer = FlightComputer(DEMO_FCS)
    sensed = {"q_dps": 0.0, "alpha_deg": 2.0, "nz_g": 1.0, "p_dps": 0.0, "r_dps": 0.0}
    computer.initialize(
        sensed=sensed, surfaces={"elevator_deg": 1.5, "aileron_deg": 0.0, "rudder_deg": 0.0}
    )
    stick = np.concatenate([np.zeros(5), np.linspace(0, 1, 20), np.ones(20)])
    out = [
        computer.step({"stick_pitch_in": s, "stick_roll_in": 0.0, "pedal_in": 0.0}, sensed)[
            "elevator_cmd_deg"
        ]
        for s in stick
    ]
    # Independent path: the batch simulation of the same law from its equilibrium, with the
    # deadband applied by hand.
    law = computer.pitch_law
    x0 = equilibrium_state(law, np.array([0.0, 0.0, 2.0, 1.0]), np.array([1.5]))
    u = np.column_stack([deadband(stick, DEMO_FCS.pitch.stick_deadband_in), np.zeros_like(stick),
                         np.full_like(stick, 2.0), np.ones_like(stick)])  # fmt: skip
    expected = simulate(law, u, x0=x0).outputs[:, 0]
    np.testing.assert_allclose(out, expected, atol=1e-12)
    assert out[0] == pytest.approx(1.5)  # trim held until the stick moves


def test_unknown_aircraft_has_no_flight_control_system() -> None:
    with pytest.raises(KeyError, match="aircraft 'f16' has no flight-control system"):
        flight_control_system("f16")
