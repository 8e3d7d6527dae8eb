"""Start values by equation error, for a card far from the flight.

The flight is another aircraft: the demo's true lateral model with its roll damping four
times larger, its weathercock stiffness five times and its dihedral three times (L_p x4,
N_beta x5, L_beta x3; the aileron's sign kept), simulated by scipy (``scipy.signal.lsim``),
with noise. From the demo card (whose L_beta, N_beta are half and 0.6 of the demo's, and
N_r 1.6 times) output error does not converge; from the equation-error start it converges
to the true values within their 2-sigma bounds, and ``identify_card`` takes that start by
itself and says so. (L_p x4 with N_beta x0.3 alone is not far enough: output error converges
from the card to the truth in 8 iterations.)"""

from collections.abc import Callable

import numpy as np
import pytest
from scipy import signal

from overplot.aircraft.derivatives import derivative, scale_derivatives
from overplot.analysis.airframe import AXES
from overplot.analysis.equation_error import equation_error
from overplot.analysis.identify import identify_card
from overplot.analysis.output_error import estimate
from overplot.analysis.records import Record
from overplot.lti.card import ModelCard
from overplot.lti.statespace import StateSpace
from overplot.sim.run import Flight

LATERAL = AXES["lateral"]
DT_S = 0.02
NOISE = {"beta_deg": 0.02, "phi_deg": 0.05, "p_dps": 0.05, "r_dps": 0.05, "ny_g": 0.001}


def _doublet(t: np.ndarray, start_s: float, width_s: float, size: float) -> np.ndarray:
    return size * (((t >= start_s) & (t < start_s + width_s)) * 1.0
                   - ((t >= start_s + width_s) & (t < start_s + 2 * width_s)))  # fmt: skip


@pytest.fixture(scope="module")
def other_aircraft(lateral_true: StateSpace) -> StateSpace:
    return scale_derivatives(lateral_true, {"L_p": 4.0, "N_beta": 5.0, "L_beta": 3.0})


@pytest.fixture(scope="module")
def flight(other_aircraft: StateSpace) -> list[Record]:
    rng = np.random.default_rng(7)
    records = []
    for k, (aileron_s, rudder_s) in enumerate([(1.0, 6.0), (5.0, 1.0)]):
        t = np.arange(0.0, 12.0, DT_S)
        u = np.column_stack([_doublet(t, aileron_s, 0.6, 4.0), _doublet(t, rudder_s, 1.0, 3.0)])
        m = other_aircraft
        _, y, _ = signal.lsim(signal.StateSpace(m.A, m.B, m.C, m.D), u, t)
        y = y + np.array([NOISE[c] for c in m.outputs]) * rng.standard_normal(y.shape)
        records.append(Record(t, m.inputs, m.outputs, u, y, f"other aircraft {k + 1}"))
    return records


def test_equation_error_lands_near_the_truth(
    flight: list[Record], lateral_wrong: StateSpace, other_aircraft: StateSpace
) -> None:
    start = equation_error(lateral_wrong, LATERAL.params, flight)
    # Biased by the noise on the regressors and the smoothing, but near.
    for name in ("Y_beta", "L_beta", "L_p", "N_beta", "N_r", "L_da", "N_dr"):
        truth = derivative(other_aircraft, name)
        assert start[name] == pytest.approx(truth, rel=0.1), name


def test_from_the_card_output_error_does_not_converge_from_equation_error_it_does(
    flight: list[Record], lateral_wrong: StateSpace, other_aircraft: StateSpace
) -> None:
    outputs = LATERAL.estimation_outputs
    from_card = estimate(lateral_wrong, LATERAL.params, flight, outputs=outputs)
    assert not from_card.converged
    start = equation_error(lateral_wrong, LATERAL.params, flight)
    result = estimate(lateral_wrong, LATERAL.params, flight, outputs=outputs, start=start)
    assert result.converged
    assert result.initial == from_card.initial  # changes are still measured from the card
    for name in LATERAL.params:
        truth = derivative(other_aircraft, name)
        assert abs(result.values[name] - truth) < result.bound_2sigma(name), name


def test_identify_card_starts_from_equation_error_by_itself_and_says_so(
    flight: list[Record], demo_cards: dict[str, ModelCard], other_aircraft: StateSpace
) -> None:
    # The axis's primary derivatives (with the cross control powers free as well, output
    # error finds its way from this card by itself).
    result = identify_card(demo_cards["lateral"], flight, params=LATERAL.params).estimate
    assert result.converged
    assert result.start == "equation error"
    assert "did not converge" in result.start_reason
    assert any("equation-error" in note for note in result.notes)
    assert result.to_dict()["start"] == "equation error"
    for name in result.names:
        assert abs(result.values[name] - derivative(other_aircraft, name)) < result.bound_2sigma(
            name
        ), name


def test_equation_error_on_the_short_period_of_the_flown_aircraft(
    pitch_small_noisy: Flight,
    short_period_true: StateSpace,
    to_record: Callable[[Flight, str], Record],
) -> None:
    # alpha_dot and q_dot on alpha, q and the elevator, from the simulator's noisy flight of
    # the (unstable) demo: near the airframe's linearization, M_q least (the pitch damping's
    # best linear value for a maneuver moves with its amplitude, docs/identification.md).
    form = AXES["short_period"]
    record = to_record(pitch_small_noisy, "short_period")
    start = equation_error(short_period_true, form.params, [record])
    for name in form.params:
        assert start[name] == pytest.approx(derivative(short_period_true, name), rel=0.15), name
