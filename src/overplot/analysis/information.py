"""The statistics of output error: the noise covariance, the cost, the information matrix,
its inverse when the data cannot tell some parameters apart, and the covariance of the
estimates corrected for colored residuals (Klein & Morelli 2006, ch. 6; Morelli & Klein,
NASA CR-194893, 1994); and the quick look's fit's uncertainty (``fit_sigmas``).

Every function takes the records' residuals ``v`` (frames, outputs), sensitivities ``S``
(frames, outputs, parameters) and weights ``w`` (1 where a sample counts, 0 where not), one
array per record.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.signal import correlate, fftconvolve

from overplot.lti.statespace import FloatArray

SINGULAR_RATIO = 1e-12
"""Singular values of M below this fraction of the largest are dropped (a parameter the data
cannot tell from the others gets no step instead of a wild one)."""


def noise_covariance(residuals: list[FloatArray], weights: list[FloatArray]) -> FloatArray:
    """Diagonal ``R``: the mean squared residual of each output over the counted samples."""
    squares = sum(np.sum(w * v**2, axis=0) for v, w in zip(residuals, weights, strict=True))
    counts = sum(np.sum(w, axis=0) for w in weights)
    variance = np.asarray(squares) / np.maximum(np.asarray(counts), 1.0)
    # A perfect fit (synthetic data) must not divide by zero.
    floor = 1e-30 * max(1.0, float(np.max(variance)))
    result: FloatArray = np.maximum(variance, floor)
    return result


def cost_of(residuals: list[FloatArray], variance: FloatArray) -> float:
    return 0.5 * float(sum(np.sum(v**2 / variance) for v in residuals))


def information(
    sens: list[FloatArray], residuals: list[FloatArray], weights: list[FloatArray], R: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """``M = sum S^T R^-1 S`` and ``g = sum S^T R^-1 v`` over all records and samples."""
    M = sum(np.einsum("tok,to,toj->kj", S, w / R, S) for S, w in zip(sens, weights, strict=True))
    g = sum(
        np.einsum("tok,to,to->k", S, w / R, v)
        for S, w, v in zip(sens, weights, residuals, strict=True)
    )
    return np.asarray(M), np.asarray(g)


def pseudo_inverse(matrix: FloatArray) -> tuple[FloatArray, NDArray[np.bool_]]:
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


def solve(matrix: FloatArray, rhs: FloatArray) -> FloatArray:
    """``matrix^-1 rhs`` with ``pseudo_inverse``: no step along what the data cannot tell."""
    solution: FloatArray = pseudo_inverse(matrix)[0] @ rhs
    return solution


def colored_covariance(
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


def fit_sigmas(
    jacobian: FloatArray, residual: FloatArray, wn_radps: float, *, linear_parameters: int
) -> tuple[float | None, float | None]:
    """The standard deviations of ``wn`` and ``zeta`` from the fit's covariance,
    ``s^2 (J^T J)^-1`` with ``J`` the Jacobian of the projected residual in ``(ln wn, zeta[,
    ln pole])``: for variable projection this is the nonlinear parameters' block of the whole
    fit's covariance (Golub & Pereyra), and ``s^2`` counts every parameter, the linear ones
    too. White residuals assumed: a quick look's uncertainty, not a Cramer-Rao bound
    corrected for colour (None when the Jacobian is singular)."""
    free = residual.size - jacobian.shape[1] - linear_parameters
    if free <= 0:
        return None, None
    s2 = float(np.sum(residual**2)) / free
    try:
        covariance = s2 * np.linalg.inv(jacobian.T @ jacobian)
    except np.linalg.LinAlgError:
        return None, None
    ln_wn_sigma, zeta_sigma = np.sqrt(np.clip(np.diag(covariance)[:2], 0.0, None))
    return wn_radps * float(ln_wn_sigma), float(zeta_sigma)  # d wn = wn d(ln wn)
