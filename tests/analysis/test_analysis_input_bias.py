"""Input biases: a measured surface whose zero is off the trim the record was taken from.

The data are made by scipy's own simulation (``scipy.signal.lsim``, inputs joined linearly
between samples), independently of overplot's simulator, from the true linear lateral model
driven by the true surfaces; the recorder reads each surface off by a constant. Output
error with input biases recovers them and the derivatives; without them a derivative takes
the bias's drift up."""

import numpy as np
import pytest
from scipy import signal

from overplot.aircraft.derivatives import derivative
from overplot.analysis.airframe import AXES
from overplot.analysis.output_error import estimate, held_input_biases
from overplot.analysis.records import Record
from overplot.lti.statespace import StateSpace

LATERAL = AXES["lateral"]
DT_S = 0.02
BIAS_DEG = {"aileron_deg": 0.3, "rudder_deg": -0.5}
NOISE = {"beta_deg": 0.02, "p_dps": 0.05, "r_dps": 0.05}


def _doublet(t: np.ndarray, start_s: float, width_s: float, size: float) -> np.ndarray:
    return size * (((t >= start_s) & (t < start_s + width_s)) * 1.0
                   - ((t >= start_s + width_s) & (t < start_s + 2 * width_s)))  # fmt: skip


@pytest.fixture(scope="module")
def biased(lateral_true: StateSpace) -> Record:
    t = np.arange(0.0, 20.0, DT_S)
    true_u = np.column_stack([_doublet(t, 1.0, 0.8, 3.0), _doublet(t, 5.0, 1.0, 2.0)])
    model = lateral_true.select(outputs=LATERAL.estimation_outputs)
    system = signal.StateSpace(model.A, model.B, model.C, model.D)
    _, y, _ = signal.lsim(system, true_u, t)
    rng = np.random.default_rng(11)
    sigma = np.array([NOISE[c] for c in model.outputs])
    measured_u = true_u + np.array([BIAS_DEG[c] for c in model.inputs])
    return Record(t, model.inputs, model.outputs, measured_u,
                  y + sigma * rng.standard_normal(y.shape), "biased surfaces")  # fmt: skip


def test_a_planted_input_bias_is_recovered_with_the_derivatives(
    biased: Record, lateral_wrong: StateSpace, lateral_true: StateSpace
) -> None:
    result = estimate(lateral_wrong, LATERAL.params, [biased], outputs=biased.outputs)
    assert result.converged
    for name, planted in BIAS_DEG.items():
        assert result.input_biases[0][name] == pytest.approx(planted, rel=0.05)
    for name in LATERAL.params:
        truth = derivative(lateral_true, name)
        assert abs(result.values[name] - truth) < 2.5 * result.bound_2sigma(name), name


def test_without_input_biases_a_derivative_is_biased(
    biased: Record, lateral_wrong: StateSpace, lateral_true: StateSpace
) -> None:
    fitted = estimate(lateral_wrong, LATERAL.params, [biased], outputs=biased.outputs)
    result = estimate(
        lateral_wrong, LATERAL.params, [biased], outputs=biased.outputs, input_bias=False
    )
    assert result.input_biases == [{}]
    # Some derivative lands far from the truth, by many of the bounds the right model gives
    # and by more than 10 % (its own bounds grow with the drift it cannot follow) ...
    off = {
        n: abs(result.values[n] - derivative(lateral_true, n)) / fitted.bound_2sigma(n)
        for n in LATERAL.params
    }
    worst = max(off, key=off.__getitem__)
    assert off[worst] > 10.0, off
    assert abs(result.values[worst] / derivative(lateral_true, worst) - 1) > 0.1
    # ... and the residuals are far above the noise.
    assert result.residual_rms["r_dps"] > 5 * NOISE["r_dps"]


def test_input_biases_are_held_where_they_would_trade_exactly(lateral_true: StateSpace) -> None:
    model = lateral_true.select(outputs=LATERAL.estimation_outputs)
    t = np.arange(0.0, 2.0, DT_S)
    still_rudder = Record(t, model.inputs, model.outputs,
                          np.column_stack([np.sin(t), 0 * t]), np.zeros((t.size, 3)))  # fmt: skip
    # With the initial state free, a record starting at the biased input's equilibrium has
    # a constant response: the same as output biases.
    assert set(held_input_biases(model, [still_rudder], initial_state="estimate")) == set(
        model.inputs
    )
    # A rudder no record moves: only its bias times N_dr would show.
    assert list(held_input_biases(model, [still_rudder], initial_state="zero")) == ["rudder_deg"]
    # An input that reaches the outputs only straight through is an output bias.
    through = StateSpace(model.A, np.zeros_like(model.B), model.C, np.ones_like(model.D),
                         states=model.states, inputs=model.inputs, outputs=model.outputs)  # fmt: skip
    assert set(held_input_biases(through, [still_rudder], initial_state="zero")) == set(
        model.inputs
    )
