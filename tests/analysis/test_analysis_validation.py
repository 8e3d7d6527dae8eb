"""The model validation step (``validation.check_model``): an identified model predicts
maneuvers it was not fitted to, derivatives held, each maneuver's output biases estimated."""

from collections.abc import Callable

import numpy as np
import pytest
from scipy import signal

from overplot.analysis.airframe import AXES
from overplot.analysis.identify import identify_card
from overplot.analysis.records import Record
from overplot.analysis.validation import check_model
from overplot.errors import ModelError
from overplot.lti.card import ModelCard
from overplot.lti.statespace import StateSpace
from overplot.sim.run import Flight

LATERAL = AXES["lateral"]


def test_the_true_model_predicts_its_own_data_with_a_planted_bias(
    lateral_true: StateSpace,
) -> None:
    # Data by scipy's simulation, outputs off by constants: the check finds the constants
    # and a perfect prediction (U = 0 to the simulation's precision).
    t = np.arange(0.0, 8.0, 0.02)
    u = np.column_stack([np.sin(2.0 * t) * (t < 3), np.cos(1.3 * t) * (t > 2)])
    u = u - u[0]
    m = lateral_true.select(outputs=LATERAL.estimation_outputs)
    _, y, _ = signal.lsim(signal.StateSpace(m.A, m.B, m.C, m.D), u, t)
    planted = np.array([0.1, -0.2, 0.3])
    check = check_model(m, [Record(t, m.inputs, m.outputs, u, y + planted, "planted")])
    maneuver = check.maneuvers[0]
    assert [maneuver.biases[c] for c in m.outputs] == pytest.approx(planted, abs=1e-6)
    for channel in m.outputs:
        assert check.channels[channel].tic < 1e-5 and check.channels[channel].rms < 1e-5
    assert not check.stabilized
    data = check.to_dict()
    assert set(data) == {"channels", "maneuvers", "stabilized"}
    assert data["maneuvers"][0]["name"] == "planted" and set(data["channels"]["p_dps"]) == {
        "tic", "rms"
    }  # fmt: skip


def test_the_identified_model_predicts_another_maneuver_better_than_the_card(
    demo_cards: dict[str, ModelCard],
    fig7_noisy: Flight,
    second_lateral_noisy: Flight,
    to_record: Callable[[Flight, str], Record],
) -> None:
    identified = identify_card(demo_cards["lateral"], [to_record(fig7_noisy, "lateral")])
    other = [to_record(second_lateral_noisy, "lateral")]
    after = check_model(identified.model, other, outputs=LATERAL.estimation_outputs)
    before = check_model(identified.initial, other, outputs=LATERAL.estimation_outputs)
    for channel in LATERAL.estimation_outputs:
        assert after.channels[channel].tic < 0.1, channel
        assert after.channels[channel].tic < before.channels[channel].tic / 3, channel
    # One maneuver: its figures are the overall ones.
    assert after.maneuvers[0].channels == after.channels
    assert "all" in after.render()


def test_no_maneuver_is_an_error(lateral_true: StateSpace) -> None:
    with pytest.raises(ModelError, match="no maneuvers"):
        check_model(lateral_true, [])
