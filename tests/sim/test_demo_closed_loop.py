"""The demonstration aircraft: unstable bare, stable augmented, and the stick-driven linear
model against the nonlinear closed loop the simulator flies."""

import numpy as np
import pytest

from overplot.aircraft.demo import DemoAircraft
from overplot.aircraft.linearize import linearize
from overplot.aircraft.model import FlightCondition
from overplot.aircraft.trim import trim
from overplot.bank.build import SURFACE_DRIVEN, build_testpoint
from overplot.bank.testpoints import parse_cards
from overplot.lti.card import ModelCard
from overplot.lti.simulate import simulate
from overplot.sim.pilot import Input, Script
from overplot.sim.run import fly

CONDITIONS = [(502.0, 0.0), (600.0, 10000.0), (700.0, 20000.0)]


def theil_u(measured: np.ndarray, predicted: np.ndarray) -> float:
    """Theil's inequality coefficient (Theil 1961; methods.md)."""
    rms = lambda v: float(np.sqrt(np.mean(v**2)))  # noqa: E731
    return rms(measured - predicted) / (rms(measured) + rms(predicted))


def card_for(vt_fps: float, alt_ft: float):
    text = (f'[[testpoint]]\nname = "T"\naircraft = "demo"\nvt_fps = {vt_fps}\n'
            f'alt_ft = {alt_ft}\ndrive = "stick"\naxes = ["longitudinal"]\n')  # fmt: skip
    (card,) = build_testpoint(parse_cards(text)[0])
    return card


@pytest.mark.parametrize(("vt_fps", "alt_ft"), CONDITIONS)
def test_bare_airframe_unstable_and_augmented_model_stable(vt_fps: float, alt_ft: float) -> None:
    aircraft = DemoAircraft()
    point = trim(aircraft, FlightCondition(alt_ft=alt_ft, vt_fps=vt_fps))
    form = SURFACE_DRIVEN["longitudinal"]
    bare = linearize(aircraft, point, states=form.states, inputs=form.inputs, outputs=form.outputs)
    real_roots = [s.real for s in bare.poles() if abs(s.imag) < 1e-9]
    assert max(real_roots) >= 1.0  # a real unstable short-period root of at least +1 rad/s
    card = card_for(vt_fps, alt_ft)
    assert card.drive == "stick" and card.model.inputs == ("stick_pitch_in",)
    assert card.model.order >= 20  # airframe, actuator, sensors, filters, law, notch, delays
    # Stable, but for one neutral mode at z = 1: the pitch integrator holds attitude and,
    # with thrust fixed and altitude left out of the model, every speed on the family of
    # steady climbs and descents through the trim is an equilibrium.
    radii = np.sort(np.abs(card.model.poles()))
    assert radii[-1] == pytest.approx(1.0, abs=1e-9)
    assert radii[-2] < 0.9999


def small_doublet_flight(amplitude_in: float = 0.5):
    plan = Script("small-doublet", "test", 8.0,
                  (Input("doublet", "stick_pitch_in", 1.0, amplitude_in, 0.5),),
                  vt_fps=600.0, alt_ft=10000.0)  # fmt: skip
    return fly(plan, instrumented=False, seed=3)


def test_linear_model_matches_the_nonlinear_closed_loop_for_a_small_doublet(
    demo_cards: dict[str, ModelCard],
) -> None:
    flight = small_doublet_flight()  # at DEMO-TP1's condition
    assert flight.truth["limits"] == []  # stays off every limit
    card = demo_cards["longitudinal"]
    assert (card.condition["vt_fps"], card.condition["alt_ft"]) == (600.0, 10000.0)
    stick = np.array(
        [[v["stick_pitch_in"] - card.trim["stick_pitch_in"]] for _, v in flight.frames]
    )
    predicted = simulate(card.model, stick, deadbands=card.deadbands).outputs
    for channel in ("alpha_deg", "q_dps", "nz_g"):
        measured = np.array([v[channel] for _, v in flight.frames]) - card.trim[channel]
        u = theil_u(measured, predicted[:, card.model.output_index(channel)])
        assert u < 0.05, f"{channel}: Theil's U {u:.3f}"
        assert np.max(np.abs(measured)) > 0.1  # the doublet did move it


def test_a_sharp_stick_rap_drives_the_elevator_into_its_rate_limit() -> None:
    plan = Script("rap", "test", 4.0, (Input("rap", "stick_pitch_in", 1.0, -3.0, 0.15),),
                  vt_fps=600.0, alt_ft=10000.0)  # fmt: skip
    flight = fly(plan, instrumented=False)
    spans = [
        s for s in flight.truth["limits"] if s["surface"] == "elevator_deg" and s["kind"] == "rate"
    ]
    assert spans and 1.0 < spans[0]["t_start"] < 1.6
    # The telemetered elevator moves no faster than its 60 deg/s rate limit (one frame apart).
    elevator = np.array([v["elevator_deg"] for _, v in flight.frames])
    assert np.max(np.abs(np.diff(elevator))) / 0.025 <= 60.0 + 1e-6
    assert np.max(np.abs(np.diff(elevator))) / 0.025 > 55.0


def test_a_jsbsim_aircraft_flies_with_its_own_flight_control_system() -> None:
    plan = Script(
        "roll-pulse",
        "test",
        4.0,
        (Input("pulse", "stick_roll_in", 1.0, 0.5, 0.5),),
        vt_fps=600.0,
        alt_ft=10000.0,
    )
    flight = fly(plan, aircraft="jsbsim:f16", instrumented=False)
    first = flight.frames[0][1]
    assert first["nz_g"] == pytest.approx(1.0, abs=0.01) and abs(first["p_dps"]) < 0.5  # trimmed
    roll = [v["p_dps"] for t, v in flight.frames if 1.0 <= t <= 1.6]
    assert max(roll) > 5.0  # a right stick rolls right
    assert flight.truth["aircraft"] == "jsbsim:f16" and flight.truth["limits"] == []
