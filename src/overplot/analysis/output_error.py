"""Output-error estimation of stability and control derivatives from maneuver records.

The method of Klein & Morelli, *Aircraft System Identification: Theory and Practice*, AIAA
2006, ch. 6: find the parameters that make the model's simulated outputs match the measured
ones, by minimizing

    J(theta) = 1/2 sum_k v[k]^T R^-1 v[k],   v = z - y_hat(theta)

with the measurement-noise covariance ``R`` estimated from the residuals (diagonal:
``R_jj = mean(v_j^2)``) and held while each step is taken (the relaxation algorithm). A step
is the Gauss-Newton one, ``M dtheta = g`` with the information matrix ``M = sum S^T R^-1 S``
and the gradient ``g = sum S^T R^-1 v``, damped Levenberg-Marquardt style
(``(M + lambda diag M) dtheta = g``) whenever the full step does not lower the cost. The
sensitivities ``S = d y_hat / d theta`` are forward differences of simulated outputs
(``response.RecordResponse``).

Records are concatenated: each starts from its own initial condition (zero, i.e. the trim,
or estimated) and may carry its own output and input biases (``held_input_biases`` says
which input biases are held, and why). Samples that are NaN (spikes found by
``outliers.despike``, gaps) count for nothing.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from overplot.analysis.estimate import POORLY_DETERMINED, Estimate, poorly_determined
from overplot.analysis.information import (
    colored_covariance,
    cost_of,
    information,
    noise_covariance,
    pseudo_inverse,
    solve,
)
from overplot.analysis.parameters import Parameterization
from overplot.analysis.records import SAMPLING_TOLERANCE, Record
from overplot.analysis.response import RecordResponse, diverges, stabilizing_gain
from overplot.errors import ModelError
from overplot.lti.statespace import FloatArray, StateSpace

STEP_TOLERANCE = 0.01
"""Converged when the Gauss-Newton step of every parameter is below this fraction of its
Cramér-Rao bound."""
MAX_DAMPING_TRIES = 12


def _prepared(
    model: StateSpace, records: Sequence[Record], outputs: Sequence[str] | None, dt_s: float | None
) -> tuple[StateSpace, list[Record], float]:
    if model.dt_s is not None:
        raise ModelError("output error estimates a continuous model's derivatives; got discrete")
    if not records:
        raise ModelError("no records to estimate from")
    chosen = model.outputs if outputs is None else tuple(outputs)
    compared = model.select(outputs=chosen)
    selected = []
    for record in records:
        missing = [n for n in model.inputs if n not in record.inputs]
        missing += [n for n in chosen if n not in record.outputs]
        if missing:
            raise ModelError(f"record {record.name!r} has no channel {missing}")
        selected.append(record.select(inputs=model.inputs, outputs=chosen))
    step = selected[0].dt_s if dt_s is None else float(dt_s)
    for record in selected:
        if abs(record.dt_s - step) > SAMPLING_TOLERANCE * step:
            raise ModelError(
                f"record {record.name!r} is sampled at {record.dt_s:.6g} s, not {step:.6g} s"
            )
    return compared, selected, step


def estimate(
    model: StateSpace,
    params: Sequence[str],
    records: Sequence[Record],
    *,
    dt_s: float | None = None,
    outputs: Sequence[str] | None = None,
    bias: bool = True,
    input_bias: bool = True,
    initial_state: str = "zero",
    stabilize: str = "auto",
    max_iter: int = 50,
    start: Mapping[str, float] | None = None,
) -> Estimate:
    """Estimate named derivatives of a continuous model by output error.

    Parameters
    ----------
    model
        The continuous model the estimation starts from (e.g. ``airframe.card_surface_model``);
        its inputs must be channels of the records.
    params
        Derivative names (``aircraft.derivatives``): ``L_beta``, ``N_r``, ``M_alpha`` ...
    records
        Maneuver records (perturbations from trim), all at one sample interval. Each may
        start anywhere; NaN output samples are excluded.
    dt_s
        The sample interval, s (the records' by default; they must agree with it).
    outputs
        The model outputs the residuals are taken over (all of the model's by default).
    bias
        Estimate a constant bias per output and record (recommended: a trim taken from a
        short quiet stretch is itself off by the noise).
    input_bias
        Estimate a constant bias per input and record (the measured surface's zero off the
        trim taken), where the records can tell it from the others (``held_input_biases``).
    initial_state
        ``"zero"``: each record starts at the trim (a maneuver window that begins quiet);
        ``"estimate"``: each record's initial state is estimated (a window cut from the
        middle of motion).
    stabilize
        ``"never"``, ``"always"`` or ``"auto"`` (when the initial model has a pole that would
        grow by more than a factor e over the longest record): feed the measured outputs back
        to hold an unstable model (``response``, stabilized output error).
    max_iter
        Gauss-Newton iterations at most.
    start
        Where the parameters start (e.g. ``equation_error.equation_error``'s estimates);
        the model's values otherwise. The estimate's ``initial`` (what a change is measured
        from) is the model's values either way.

    Returns
    -------
    Estimate
        See ``estimate.Estimate``; ``converged`` is False (not an exception) when the
        iterations ran out, so that a quick look still shows where it was heading.
    """
    if initial_state not in ("zero", "estimate"):
        raise ModelError(f"initial_state must be 'zero' or 'estimate', got {initial_state!r}")
    if stabilize not in ("auto", "always", "never"):
        raise ModelError(f"stabilize must be 'auto', 'always' or 'never', got {stabilize!r}")
    compared, selected, _ = _prepared(model, records, outputs, dt_s)
    parameterization = Parameterization(compared, params)
    theta0 = parameterization.values()
    first = theta0 if start is None else np.array([float(start[n]) for n in params])
    stabilized = stabilize == "always" or (
        stabilize == "auto" and diverges(parameterization.model_at(first), selected)
    )

    def gain_at(vector: FloatArray) -> FloatArray | None:
        if not stabilized:
            return None
        return stabilizing_gain(parameterization.model_at(vector[: len(params)]))

    held = held_input_biases(compared, selected, initial_state=initial_state) if input_bias else {}
    free_inputs = [j for j, n in enumerate(compared.inputs) if input_bias and n not in held]
    response = RecordResponse(
        parameterization,
        selected,
        gain=None,
        estimate_x0=initial_state == "estimate",
        bias=bias,
        input_bias=free_inputs,
    )
    vector = np.concatenate([first, np.zeros(response.n_params - len(params))])
    response.gain = gain_at(vector)
    weights = [np.isfinite(r.z).astype(np.float64) for r in selected]
    measured = [np.nan_to_num(r.z) for r in selected]

    def residuals_at(candidate: FloatArray) -> tuple[list[FloatArray], list[FloatArray]]:
        predicted = response.outputs(candidate)
        return predicted, [
            w * (z - y) for z, y, w in zip(measured, predicted, weights, strict=True)
        ]

    predicted, residuals = residuals_at(vector)
    R = noise_covariance(residuals, weights)
    cost = cost_of(residuals, R)
    damping = 1e-3
    converged = False
    iterations = 0
    for iterations in range(1, max_iter + 1):  # noqa: B007 (the count is reported)
        sens = response.sensitivities(vector, predicted)
        M, g = information(sens, residuals, weights, R)
        bound = np.sqrt(np.maximum(np.diag(pseudo_inverse(M)[0]), 0.0))
        # Converged when the full Gauss-Newton step is a small fraction of the bounds: what
        # is left to gain is far inside the uncertainty.
        newton = solve(M, g)
        if np.all(np.abs(newton) <= STEP_TOLERANCE * bound):
            converged = True
            break
        step = solve(M + damping * np.diag(np.diag(M)), g)
        for _ in range(MAX_DAMPING_TRIES):
            trial = vector + step
            trial_predicted, trial_residuals = residuals_at(trial)
            if cost_of(trial_residuals, R) < cost:
                damping = max(damping / 10.0, 1e-9)
                break
            damping *= 10.0
            step = solve(M + damping * np.diag(np.diag(M)), g)
        else:
            # Not even a step damped to almost nothing lowers the cost: at the minimum to
            # the precision of the simulation (data the model fits exactly end here).
            converged = True
            break
        vector, predicted, residuals = trial, trial_predicted, trial_residuals
        # Relaxation: R (and the stabilizing gain) re-estimated at the new parameters.
        if stabilized:
            response.gain = gain_at(vector)
            predicted, residuals = residuals_at(vector)
        R = noise_covariance(residuals, weights)
        cost = cost_of(residuals, R)

    sens = response.sensitivities(vector, predicted)
    M, _ = information(sens, residuals, weights, R)
    M_inverse, unresolved = pseudo_inverse(M)
    conventional = np.sqrt(np.maximum(np.diag(M_inverse), 0.0))
    covariance = colored_covariance(M_inverse, sens, residuals, weights, R)
    corrected = np.sqrt(np.maximum(np.diag(covariance), 0.0))
    # What the data cannot resolve has no finite bound (not the zero a pseudo-inverse gives).
    conventional[unresolved] = np.inf
    corrected[unresolved] = np.inf
    return _result(
        parameterization, response, vector, theta0, conventional, corrected, covariance,
        converged=converged, iterations=iterations, cost=cost, R=R, weights=weights,
        stabilized=stabilized, held_inputs=held,
    )  # fmt: skip


def held_input_biases(
    model: StateSpace, records: Sequence[Record], *, initial_state: str
) -> dict[str, str]:
    """The inputs whose bias is held at zero, each with the reason.

    An input bias is a step at the record's start through the model's dynamics, which the
    records tell from a constant output bias by the transient it drives. Two cases have no
    transient to tell it by, and the parameters would trade exactly; a third makes it
    trade with a derivative:

    - the initial states estimated: a record starting at the equilibrium the biased input
      holds has a constant response, the same as output biases, so every input bias is held;
    - an input that reaches the compared outputs only straight through (a zero column of
      ``B``): its bias is ``D b_u``, a combination of output biases, so it is held;
    - an input that no record moves: only the product of its bias and its control
      derivative shows, so it is held (where another record moves the input, that record
      fixes the derivative and the step fixes the bias).
    """
    if initial_state == "estimate":
        reason = "the initial state is estimated: an input bias would trade with it exactly"
        return {n: reason for n in model.inputs}
    held = {}
    for j, name in enumerate(model.inputs):
        if not np.any(model.B[:, j]):
            held[name] = "it feeds the outputs only straight through: its bias is an output bias"
        elif not any(np.ptp(r.u[:, j]) > 0 for r in records):
            held[name] = "no record moves it: its bias would trade with its derivatives"
    return held


def _result(
    parameterization: Parameterization,
    response: RecordResponse,
    vector: FloatArray,
    theta0: FloatArray,
    conventional: FloatArray,
    corrected: FloatArray,
    covariance: FloatArray,
    *,
    converged: bool,
    iterations: int,
    cost: float,
    R: FloatArray,
    weights: list[FloatArray],
    stabilized: bool,
    held_inputs: dict[str, str],
) -> Estimate:
    names = parameterization.names
    n = len(names)
    model = parameterization.model
    theta, x0s, biases, input_biases = response.split(vector)
    sd = corrected[:n]
    scale = np.where((sd > 0) & np.isfinite(sd), sd, 1.0)
    correlation = np.where(
        np.outer(np.isfinite(sd), np.isfinite(sd)), covariance[:n, :n] / np.outer(scale, scale), 0.0
    )
    notes = []
    if stabilized:
        notes.append(
            "stabilized output error: the measured outputs were fed back to hold the unstable "
            "model on the flight's trajectory"
        )
    unresolved = [names[k] for k in range(n) if not np.isfinite(sd[k])]
    if unresolved:
        notes.append(
            f"not identifiable from these records (no information, or not separable from "
            f"the others): {unresolved}; they were held"
        )
    poor = [names[k] for k in range(n) if poorly_determined(float(theta[k]), float(sd[k]))]
    if poor:
        notes.append(
            f"poorly determined by these records (standard error above {POORLY_DETERMINED:.0%} "
            f"of the estimate): {poor}; hold them at the model's values"
        )
    for why in dict.fromkeys(held_inputs.values()):
        held = [n for n, reason in held_inputs.items() if reason == why]
        notes.append(f"input bias of {', '.join(held)} held: {why}")
    frames = int(sum(w.shape[0] for w in weights))
    excluded = int(sum(np.sum(w == 0.0) for w in weights))
    return Estimate(
        names=names,
        values={k: float(v) for k, v in zip(names, theta, strict=True)},
        initial={k: float(v) for k, v in zip(names, theta0, strict=True)},
        std={k: float(v) for k, v in zip(names, sd, strict=True)},
        cramer_rao={k: float(v) for k, v in zip(names, conventional[:n], strict=True)},
        correlation={
            a: {b: float(correlation[i, j]) for j, b in enumerate(names)}
            for i, a in enumerate(names)
        },
        converged=converged,
        iterations=iterations,
        cost=cost,
        outputs=model.outputs,
        residual_rms={k: float(np.sqrt(v)) for k, v in zip(model.outputs, R, strict=True)},
        biases=[dict(zip(model.outputs, map(float, b), strict=True)) for b in biases],
        input_biases=[
            {model.inputs[j]: float(b[j]) for j in response.input_bias} for b in input_biases
        ],
        initial_states=[dict(zip(model.states, map(float, x), strict=True)) for x in x0s],
        records=tuple(r.name for r in response.records),
        frames=frames,
        excluded=excluded,
        stabilized=stabilized,
        notes=tuple(notes),
    )
