"""``identify_card``, the one call behind ``overplot identify``, and the maneuver windows of a
recording that has no maneuver marks."""

import json

import numpy as np
import pytest

from overplot.analysis.identify import identify_card
from overplot.analysis.records import Record, record_from_channels
from overplot.analysis.windows import maneuver_windows
from overplot.errors import ModelError
from overplot.lti.card import ModelCard
from overplot.sim.run import Flight


def channels(flight: Flight) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    t = np.array([t for t, _ in flight.frames])
    return t, {c: np.array([v[c] for _, v in flight.frames]) for c in flight.channels}


def test_windows_follow_the_pilots_inputs(fig7_noisy: Flight) -> None:
    t, values = channels(fig7_noisy)
    windows = maneuver_windows(t, {c: values[c] for c in ("stick_roll_in", "pedal_in")})
    # The pulse at 2.5 s, the lateral doublet (4.8 s) and the rudder doublet (7.5 s) follow
    # each other closer than the engine's quiet period (MANEUVER_QUIET_S), so they are one
    # maneuver, as the engine finds it live: from a second before the pulse to the end.
    assert windows == [pytest.approx((1.5, 12.0))]
    truth = fig7_noisy.truth["maneuvers"]
    assert windows[0][0] < truth[0]["t_start"] and truth[-1]["t_end"] <= windows[0][1]
    with pytest.raises(ModelError, match="no input traces"):
        maneuver_windows(t, {})


def test_identify_a_lateral_card(demo_cards: dict[str, ModelCard], fig7_noisy: Flight) -> None:
    card = demo_cards["lateral"]
    t, values = channels(fig7_noisy)
    record = record_from_channels(t, values, inputs=card.model.inputs, outputs=card.model.outputs,
                                  name="x29-fig7")  # fmt: skip
    result = identify_card(card, [record])
    assert set(result.estimate.moved()) == {"L_beta", "N_beta", "N_r"}
    assert result.spikes[0]["beta_deg"] and set(result.spikes[0]) == {"beta_deg"}
    assert result.card is not None and "identification" in result.card.provenance
    assert result.estimate.outputs == ("beta_deg", "p_dps", "r_dps")
    assert result.estimate.start == "card" and result.estimate.start_reason == ""


def test_identify_a_stick_driven_longitudinal_card(
    demo_cards: dict[str, ModelCard], pitch_small_noisy: Flight
) -> None:
    card = demo_cards["longitudinal"]  # stick-driven, and without deliberate errors
    t, values = channels(pitch_small_noisy)
    record = record_from_channels(t, values, inputs=("elevator_deg",),
                                  outputs=("alpha_deg", "q_dps"), name="pitch")  # fmt: skip
    result = identify_card(card, [record.window(0.5, 12.0)])
    assert result.card is None  # a stick-driven card is rebuilt by the model bank
    assert result.estimate.stabilized
    # The card's pitch derivatives are right: nothing moved but, perhaps, the pitch damping,
    # whose best linear value for this maneuver is up to 15 % off the linearization (see
    # test_analysis_short_period.py).
    assert set(result.estimate.moved()) <= {"M_q"}


def _record(flight: Flight, name: str, window: tuple[float, float] | None = None) -> Record:
    t, values = channels(flight)
    record = record_from_channels(t, values, inputs=("aileron_deg", "rudder_deg"),
                                  outputs=("beta_deg", "p_dps", "r_dps"), name=name)  # fmt: skip
    return record if window is None else record.window(*window)


def test_two_maneuvers_estimated_jointly_bound_tighter_than_either(
    demo_cards: dict[str, ModelCard], fig7_noisy: Flight, second_lateral_noisy: Flight
) -> None:
    card = demo_cards["lateral"]
    first, second = _record(fig7_noisy, "x29-fig7"), _record(second_lateral_noisy, "3211")
    alone = [identify_card(card, [r]).estimate for r in (first, second)]
    joint = identify_card(card, [first, second]).estimate
    assert joint.converged and joint.records == ("x29-fig7", "3211")
    assert joint.frames == first.frames + second.frames
    # Each record keeps its own initial state and biases (the second starts from its own trim).
    assert len(joint.biases) == 2 and joint.biases[0] != joint.biases[1]
    # The information of independent records adds: the joint Cramer-Rao bound of every
    # derivative is no wider than either record's alone.
    for name in joint.names:
        assert joint.cramer_rao[name] <= min(a.cramer_rao[name] for a in alone), name


def test_a_fit_that_did_not_converge_gives_no_verdict(
    demo_cards: dict[str, ModelCard], fig7_noisy: Flight
) -> None:
    # From the card's deliberately wrong model, one Gauss-Newton step does not reach the
    # minimum: the estimates are where the iterations stopped, and say nothing.
    result = identify_card(demo_cards["lateral"], [_record(fig7_noisy, "x29-fig7")], max_iter=1)
    estimate = result.estimate
    assert not estimate.converged and estimate.iterations == 1
    assert estimate.verdict() == "no verdict: the fit did not converge in 1 iteration"
    assert estimate.moved() == ()
    data = json.loads(estimate.to_json())
    assert data["converged"] is False and data["moved"] == []
    assert not any(p["moved"] for p in data["parameters"].values())
    assert "<<" not in estimate.render()


def test_correlated_pairs_of_a_maneuver_that_excites_little(
    demo_cards: dict[str, ModelCard], fig7_noisy: Flight
) -> None:
    # The aileron pulse alone (the first 2.3 s of x29-fig7) moves p and r in one ratio: the
    # roll damping and the roll due to yaw rate trade one for the other. The doublets after
    # it (rudder among them) tell them apart.
    card = demo_cards["lateral"]
    pulse = identify_card(card, [_record(fig7_noisy, "pulse", (1.5, 3.8))]).estimate
    whole = identify_card(card, [_record(fig7_noisy, "x29-fig7")]).estimate
    pairs = {(a, b): r for a, b, r in pulse.correlated()}
    assert ("L_p", "L_r") in pairs and ("L_p", "L_r") not in {p[:2] for p in whole.correlated()}
    # Exactly the pairs whose correlation coefficient exceeds 0.9 in magnitude, each once.
    names = pulse.names
    expected = {
        (a, b) for i, a in enumerate(names) for b in names[i + 1 :]
        if abs(pulse.correlation[a][b]) > 0.9
    }  # fmt: skip
    assert set(pairs) == expected
    line = pulse.correlated_line()
    assert line is not None and "\n" not in line
    assert f"L_p and L_r are correlated ({pairs['L_p', 'L_r']:.2f})" in line
    assert line.endswith(": these maneuvers do not tell them apart")
    data = json.loads(pulse.to_json())
    assert [tuple(p) for p in data["correlated"]] == list(pulse.correlated())
