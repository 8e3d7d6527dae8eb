"""The nonlinear prediction (compare/nonlinear.py) on its own: hands-off at a trim it
predicts the trim; fed the pilot's inputs of a flight the simulator flew without
instruments, it is that flight (limits and all), from whichever trim it is reset at."""

from dataclasses import replace

import numpy as np
import pytest

from overplot.channels import PILOT_CONTROLS
from overplot.compare.nonlinear import NonlinearPredictor, nonlinear_predictors
from overplot.lti.card import ModelCard
from overplot.sim.pilot import Input, Script
from overplot.sim.run import Flight, fly

TP1 = {"vt_fps": 600.0, "alt_ft": 10000.0}
CHANNELS = ("alpha_deg", "q_dps", "theta_deg", "nz_g", "beta_deg", "p_dps", "r_dps",
            "phi_deg", "elevator_deg", "aileron_deg", "rudder_deg")  # fmt: skip


def flown(vt_fps: float, alt_ft: float) -> Flight:
    """A pitch doublet, a sharp rap into the rate limit, a roll pulse and a pedal doublet."""
    plan = Script(
        "mixed",
        "test",
        8.0,
        (
            Input("doublet", "stick_pitch_in", 0.5, 0.5, 0.5),
            Input("rap", "stick_pitch_in", 3.0, -3.0, 0.15),
            Input("pulse", "stick_roll_in", 4.5, 0.5, 0.5),
            Input("doublet", "pedal_in", 6.0, 0.5, 0.5),
        ),
        vt_fps=vt_fps,
        alt_ft=alt_ft,
    )
    return fly(plan, instrumented=False)


def predict(predictor: NonlinearPredictor, flight: Flight) -> list[dict[str, float]]:
    _, first = flight.frames[0]
    predictor.reset({"vt_fps": first["vt_fps"], "alt_ft": first["alt_ft"]})
    # The pilot's controls are neutral at the trim (the pilot's own small wander is input).
    return [predictor.step({c: values[c] for c in PILOT_CONTROLS}) for _, values in flight.frames]


def test_stepped_before_reset_it_says_so() -> None:
    predictor = NonlinearPredictor("demo", condition=TP1, outputs=CHANNELS)
    with pytest.raises(RuntimeError, match="before it was reset"):
        predictor.step(dict.fromkeys(PILOT_CONTROLS, 0.0))


def test_hands_off_at_the_trim_it_predicts_the_trim() -> None:
    predictor = NonlinearPredictor("demo", condition=TP1, outputs=(*CHANNELS, "vt_fps"))
    predictor.reset({})  # no speed or altitude captured: the test point's
    for _ in range(200):
        out = predictor.step(dict.fromkeys(PILOT_CONTROLS, 0.0))
        assert set(out) == {*CHANNELS, "vt_fps"}
        assert max(abs(v) for v in out.values()) < 1e-9, out


@pytest.mark.parametrize(("vt_fps", "alt_ft"), [(600.0, 10000.0), (500.0, 5000.0)])
def test_fed_the_pilots_inputs_it_flies_the_simulators_flight(vt_fps: float, alt_ft: float) -> None:
    flight = flown(vt_fps, alt_ft)
    assert any(s["kind"] == "rate" for s in flight.truth["limits"])  # the rap saturated
    # The condition is TP1's; the trim captured at initialize decides where it flies.
    predictor = NonlinearPredictor("demo", condition=TP1, outputs=CHANNELS)
    predicted = predict(predictor, flight)
    _, first = flight.frames[0]
    for channel in CHANNELS:
        truth = np.array([values[channel] - first[channel] for _, values in flight.frames])
        got = np.array([p[channel] for p in predicted])
        assert np.max(np.abs(truth)) > 0.05, channel  # the inputs moved it
        np.testing.assert_allclose(got, truth, rtol=0, atol=1e-9 * np.max(np.abs(truth)))


def test_a_demo_test_point_gets_one_prediction_of_its_cards_channels(
    demo_cards: dict[str, ModelCard],
) -> None:
    (predictor,) = nonlinear_predictors(demo_cards)
    assert predictor.source == "nonlinear" and predictor.inputs == PILOT_CONTROLS
    every = [o for card in demo_cards.values() for o in card.model.outputs]
    assert set(predictor.outputs) == {o for o in every if not o.endswith("_rate_dps")}
    assert len(predictor.outputs) == len(set(predictor.outputs))  # each once
    assert predictor.condition["vt_fps"] == demo_cards["longitudinal"].condition["vt_fps"]


def test_an_aircraft_without_a_flight_control_system_gets_none(
    demo_cards: dict[str, ModelCard],
) -> None:
    f16 = {
        axis: replace(card, provenance={**card.provenance, "aircraft": "f16"})
        for axis, card in demo_cards.items()
    }
    assert nonlinear_predictors(f16) == []
