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
or estimated) and may carry its own output biases. Samples that are NaN (spikes found by
``outliers.despike``, gaps) count for nothing.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray
from scipy.signal import correlate, fftconvolve

from overplot.analysis.estimate import POORLY_DETERMINED, Estimate, poorly_determined
from overplot.analysis.parameters import Parameterization
from overplot.analysis.records import SAMPLING_TOLERANCE, Record
from overplot.analysis.response import RecordResponse, stabilizing_gain
from overplot.errors import ModelError
from overplot.lti.statespace import FloatArray, StateSpace

STEP_TOLERANCE = 0.01
"""Converged when the Gauss-Newton step of every parameter is below this fraction of its
Cramér-Rao bound."""
MAX_DAMPING_TRIES = 12
SINGULAR_RATIO = 1e-12
"""Singular values of M below this fraction of the largest are dropped (a parameter the data
cannot tell from the others gets no step instead of a wild one)."""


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


def _noise_covariance(residuals: list[FloatArray], weights: list[FloatArray]) -> FloatArray:
    """Diagonal ``R``: the mean squared residual of each output over the counted samples."""
    squares = sum(np.sum(w * v**2, axis=0) for v, w in zip(residuals, weights, strict=True))
    counts = sum(np.sum(w, axis=0) for w in weights)
    variance = np.asarray(squares) / np.maximum(np.asarray(counts), 1.0)
    # A perfect fit (synthetic data) must not divide by zero.
    floor = 1e-30 * max(1.0, float(np.max(variance)))
    result: FloatArray = np.maximum(variance, floor)
    return result


def _cost(residuals: list[FloatArray], variance: FloatArray) -> float:
    return 0.5 * float(sum(np.sum(v**2 / variance) for v in residuals))


def _information(
    sens: list[FloatArray], residuals: list[FloatArray], weights: list[FloatArray], R: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """``M = sum S^T R^-1 S`` and ``g = sum S^T R^-1 v`` over all records and samples."""
    M = sum(np.einsum("tok,to,toj->kj", S, w / R, S) for S, w in zip(sens, weights, strict=True))
    g = sum(
        np.einsum("tok,to,to->k", S, w / R, v)
        for S, w, v in zip(sens, weights, residuals, strict=True)
    )
    return np.asarray(M), np.asarray(g)


def _pseudo_inverse(matrix: FloatArray) -> tuple[FloatArray, NDArray[np.bool_]]:
    """The inverse of an information-like matrix, and which parameters it cannot resolve.

    The matrix is first scaled to unit diagonal (the parameters' units differ by orders of
    magnitude), then inverted by singular values with those below ``SINGULAR_RATIO`` of the
    largest dropped (Klein & Morelli's advice for near-singular information matrices). A
    parameter with no information, or with a share of a dropped direction, is unresolved.
    """
    diagonal = np.sqrt(np.maximum(np.diag(matrix), 0.0))
    blind = diagonal <= SINGULAR_RATIO * max(float(np.max(diagonal)), 1e-300)
    scale = np.where(blind, 1.0, diagonal)
    scaled = matrix / np.outer(scale, scale)
    scaled[blind, :] = 0.0
    scaled[:, blind] = 0.0
    U, s, Vt = np.linalg.svd(scaled)
    keep = s > SINGULAR_RATIO * max(float(s[0]), 1e-300)
    inverse_s = np.where(keep, 1.0 / np.where(keep, s, 1.0), 0.0)
    inverse: FloatArray = ((Vt.T * inverse_s) @ U.T) / np.outer(scale, scale)
    unresolved = blind | np.any(np.abs(Vt[~keep]) > 0.1, axis=0)
    return inverse, unresolved


def _solve(matrix: FloatArray, rhs: FloatArray) -> FloatArray:
    """``matrix^-1 rhs`` with ``_pseudo_inverse``: no step along what the data cannot tell."""
    solution: FloatArray = _pseudo_inverse(matrix)[0] @ rhs
    return solution


def _colored_covariance(
    M_inverse: FloatArray,
    sens: list[FloatArray],
    residuals: list[FloatArray],
    weights: list[FloatArray],
    R: FloatArray,
) -> FloatArray:
    """``M^-1 [sum_i sum_k S_i^T R^-1 Rvv(i - k) R^-1 S_k] M^-1`` (Morelli & Klein 1994).

    ``Rvv`` is each output's residual autocorrelation within a record (the biased estimate,
    which is positive semidefinite; outputs and records are taken as uncorrelated, as ``R``
    is diagonal). The double sum is a convolution, done by FFT.
    """
    middle = np.zeros_like(M_inverse)
    for S, v, w in zip(sens, residuals, weights, strict=True):
        for j in range(v.shape[1]):
            counted = max(float(np.sum(w[:, j])), 1.0)
            auto = correlate(v[:, j], v[:, j], mode="full") / counted  # lags -(N-1) .. N-1
            scaled = S[:, j, :] * (w[:, j] / R[j])[:, None]  # R^-1 S, zero where excluded
            frames = v.shape[0]
            smeared = fftconvolve(auto[:, None], scaled, axes=0)[frames - 1 : 2 * frames - 1]
            middle += scaled.T @ smeared
    covariance: FloatArray = M_inverse @ middle @ M_inverse
    return 0.5 * (covariance + covariance.T)


def estimate(
    model: StateSpace,
    params: Sequence[str],
    records: Sequence[Record],
    *,
    dt_s: float | None = None,
    outputs: Sequence[str] | None = None,
    bias: bool = True,
    initial_state: str = "zero",
    stabilize: str = "auto",
    max_iter: int = 50,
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
    longest_s = max(float(r.t_s[-1] - r.t_s[0]) for r in selected)
    growth = float(np.max(compared.poles().real)) * longest_s
    stabilized = bool(stabilize == "always" or (stabilize == "auto" and growth > 1.0))

    def gain_at(vector: FloatArray) -> FloatArray | None:
        if not stabilized:
            return None
        return stabilizing_gain(parameterization.model_at(vector[: len(params)]))

    theta0 = parameterization.values()
    response = RecordResponse(
        parameterization, selected, gain=None, estimate_x0=initial_state == "estimate", bias=bias
    )
    vector = np.concatenate([theta0, np.zeros(response.n_params - len(params))])
    response.gain = gain_at(vector)
    weights = [np.isfinite(r.z).astype(np.float64) for r in selected]
    measured = [np.nan_to_num(r.z) for r in selected]

    def residuals_at(candidate: FloatArray) -> tuple[list[FloatArray], list[FloatArray]]:
        predicted = response.outputs(candidate)
        return predicted, [
            w * (z - y) for z, y, w in zip(measured, predicted, weights, strict=True)
        ]

    predicted, residuals = residuals_at(vector)
    R = _noise_covariance(residuals, weights)
    cost = _cost(residuals, R)
    damping = 1e-3
    converged = False
    iterations = 0
    for iterations in range(1, max_iter + 1):  # noqa: B007 (the count is reported)
        sens = response.sensitivities(vector, predicted)
        M, g = _information(sens, residuals, weights, R)
        bound = np.sqrt(np.maximum(np.diag(_pseudo_inverse(M)[0]), 0.0))
        # Converged when the full Gauss-Newton step is a small fraction of the bounds: what
        # is left to gain is far inside the uncertainty.
        newton = _solve(M, g)
        if np.all(np.abs(newton) <= STEP_TOLERANCE * bound):
            converged = True
            break
        step = _solve(M + damping * np.diag(np.diag(M)), g)
        for _ in range(MAX_DAMPING_TRIES):
            trial = vector + step
            trial_predicted, trial_residuals = residuals_at(trial)
            if _cost(trial_residuals, R) < cost:
                damping = max(damping / 10.0, 1e-9)
                break
            damping *= 10.0
            step = _solve(M + damping * np.diag(np.diag(M)), g)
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
        R = _noise_covariance(residuals, weights)
        cost = _cost(residuals, R)

    sens = response.sensitivities(vector, predicted)
    M, _ = _information(sens, residuals, weights, R)
    M_inverse, unresolved = _pseudo_inverse(M)
    conventional = np.sqrt(np.maximum(np.diag(M_inverse), 0.0))
    covariance = _colored_covariance(M_inverse, sens, residuals, weights, R)
    corrected = np.sqrt(np.maximum(np.diag(covariance), 0.0))
    # What the data cannot resolve has no finite bound (not the zero a pseudo-inverse gives).
    conventional[unresolved] = np.inf
    corrected[unresolved] = np.inf
    return _result(
        parameterization, response, vector, theta0, conventional, corrected, covariance,
        converged=converged, iterations=iterations, cost=cost, R=R, weights=weights,
        stabilized=stabilized,
    )  # fmt: skip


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
) -> Estimate:
    names = parameterization.names
    n = len(names)
    model = parameterization.model
    theta, x0s, biases = response.split(vector)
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
        initial_states=[dict(zip(model.states, map(float, x), strict=True)) for x in x0s],
        records=tuple(r.name for r in response.records),
        frames=frames,
        excluded=excluded,
        stabilized=stabilized,
        notes=tuple(notes),
    )
