"""The second-order fit's residual, compiled (``modes.fit_second_order``'s inner loop).

The fit evaluates its variable-projection residual some 150 to 600 times a trace (a grid for
the start, then ``least_squares``); each evaluation discretizes the basis modes under the
triangle hold (``hold.triangle_hold``: Van Loan's block exponential), runs the basis states'
forced and free responses over the window and solves the linear part by least squares. In
numpy that is a ``StateSpace``, a ``scipy.linalg.expm`` and a dozen ``lfilter`` calls an
evaluation, and a campaign's maneuvers spent nearly all their time there. Here one call
evaluates a candidate (or the whole grid): the block exponential by scaling and squaring of
its Taylor series (the matrices are 3x3 and 4x4), the responses by their recursions, the
linear part by ``np.linalg.lstsq`` (LAPACK's ``gelsd``, as numpy's, with numpy's default
``rcond``). The same residual as the numpy formulation to rounding
(tests/analysis/test_analysis_mode_kernels.py holds it against one).
"""

from __future__ import annotations

import math

import numpy as np

from overplot.aircraft.compiled import compiled
from overplot.lti.statespace import FloatArray

TAYLOR_TERMS = 18
"""Terms of the exponential's series once scaled to a 1-norm of at most ``SCALED_NORM``:
the first term left out is below 1e-30 of the sum."""
SCALED_NORM = 0.25


@compiled
def _matmul(a: FloatArray, b: FloatArray) -> FloatArray:
    n, m, p = a.shape[0], a.shape[1], b.shape[1]
    out = np.zeros((n, p))
    for i in range(n):
        for k in range(m):
            aik = a[i, k]
            for j in range(p):
                out[i, j] += aik * b[k, j]
    return out


@compiled
def _expm(m: FloatArray) -> FloatArray:
    """``e^m`` of a small matrix: scaling and squaring of the Taylor series."""
    n = m.shape[0]
    norm = 0.0
    for j in range(n):
        norm = max(norm, np.sum(np.abs(m[:, j])))
    squarings = 0
    while norm > SCALED_NORM:
        norm /= 2.0
        squarings += 1
    scaled = m / 2.0**squarings
    result = np.eye(n)
    term = np.eye(n)
    for k in range(1, TAYLOR_TERMS + 1):
        term = _matmul(term, scaled) / k
        result += term
    for _ in range(squarings):
        result = _matmul(result, result)
    return result


@compiled
def _hold(a: FloatArray, dt: float, zoh: bool) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``phi``, ``now`` and ``following`` of ``x' = a x + e_last u`` under the triangle hold:
    ``x[k+1] = phi x[k] + now u[k] + following u[k+1]`` (``hold.triangle_hold``'s ``B``); under
    the zero-order hold (``zoh``: each sample held to the next) ``following`` is 0."""
    n = a.shape[0]
    block = np.zeros((n + 2, n + 2))
    block[:n, :n] = a * dt
    block[n - 1, n] = dt
    block[n, n + 1] = 1.0
    exponential = _expm(block)
    following = exponential[:n, n + 1].copy()
    if zoh:
        return exponential[:n, :n].copy(), exponential[:n, n].copy(), np.zeros(n)
    return exponential[:n, :n].copy(), exponential[:n, n].copy() - following, following


@compiled
def design_columns(real_pole: bool, free: bool, inputs: int = 1) -> int:
    """The fit's linear parameters: each basis state's forced response to each input (2, 3
    with the real pole, 4 with it and the spiral's integrator, an input), its free responses
    from each state (4, 5), and a constant."""
    states = 4 if real_pole else 2
    return states * inputs + ((5 if real_pole else 4) if free else 0) + 1


@compiled
def _forced(design: FloatArray, first: int, phi: FloatArray, now: FloatArray,
            following: FloatArray, u: FloatArray) -> int:  # fmt: skip
    """A block's forced states in ``design``'s columns from ``first`` (``x[k] = phi x[k-1] +
    now u[k-1] + following u[k]``, nothing before the window); return the next column. The
    blocks are 2x2 or 1x1: their states are scalars here, not arrays (a call a sample)."""
    previous = 0.0
    if phi.shape[0] == 1:
        a, b0, b1, x = phi[0, 0], now[0], following[0], 0.0
        for k in range(u.size):
            x = a * x + b0 * previous + b1 * u[k]
            design[k, first] = x
            previous = u[k]
        return first + 1
    a, b, c, d = phi[0, 0], phi[0, 1], phi[1, 0], phi[1, 1]
    x0 = x1 = 0.0
    for k in range(u.size):
        x0, x1 = (
            a * x0 + b * x1 + now[0] * previous + following[0] * u[k],
            c * x0 + d * x1 + now[1] * previous + following[1] * u[k],
        )
        design[k, first] = x0
        design[k, first + 1] = x1
        previous = u[k]
    return first + 2


@compiled
def _free(design: FloatArray, column: int, phi: FloatArray, frames: int) -> int:
    """The free responses ``x[k] = phi^k e_j`` of a 2x2 or 1x1 block, state ``i`` of start
    ``j`` in column ``column + j * n + i``; return the next column."""
    if phi.shape[0] == 1:
        x = 1.0
        for k in range(frames):
            design[k, column] = x
            x *= phi[0, 0]
        return column + 1
    a, b, c, d = phi[0, 0], phi[0, 1], phi[1, 0], phi[1, 1]
    for j in range(2):
        x0, x1 = (1.0, 0.0) if j == 0 else (0.0, 1.0)
        for k in range(frames):
            design[k, column + 2 * j] = x0
            design[k, column + 2 * j + 1] = x1
            x0, x1 = a * x0 + b * x1, c * x0 + d * x1
    return column + 4


@compiled
def residual(x: FloatArray, u: FloatArray, keep: np.ndarray, target: FloatArray, dt: float,
             real_pole: bool, free: bool, zoh: bool = False) -> FloatArray:  # fmt: skip
    """The fit's residual at ``x = (ln wn, zeta[, ln pole])``: the best linear combination
    of the basis responses (forced, free when ``free``, a constant) minus ``target`` (the
    trace's samples where ``keep``); ``u`` the inputs (samples by inputs: every one drives
    the same modes), under the triangle hold, or the zero-order hold (``zoh``: a discrete
    model's simulation, each sample held to the next).

    With the real pole (a roll-rate response) the basis also has the input's integral, the
    spiral as a window far shorter than its time constant sees it: its pole near the origin
    is nearly cancelled by the roll rate's zero there, but not quite, and where the Dutch roll
    is cancelled too (its zeros on its poles) that small slow term is all the fit's pair has
    left to fit, the pair then taking the roll mode and the real pole the spiral (DEMO-TP2)."""
    wn, zeta = math.exp(x[0]), x[1]
    frames, inputs = u.shape
    design = np.zeros((frames, design_columns(real_pole, free, inputs)))
    oscillatory = np.zeros((2, 2))
    oscillatory[0, 1] = 1.0
    oscillatory[1, 0], oscillatory[1, 1] = -(wn**2), -2.0 * zeta * wn
    phi, now, following = _hold(oscillatory, dt, zoh)
    # The real pole's block (computed either way: numba types a name bound on one branch).
    phi1, now1, following1 = _hold(np.full((1, 1), -math.exp(x[-1])), dt, zoh)
    phi0, now0, following0 = _hold(np.zeros((1, 1)), dt, zoh)  # the integrator
    column = 0
    for j in range(inputs):
        one = u[:, j].copy()
        column = _forced(design, column, phi, now, following, one)
        if real_pole:
            column = _forced(design, column, phi1, now1, following1, one)
            column = _forced(design, column, phi0, now0, following0, one)
    if free:
        column = _free(design, column, phi, frames)
        if real_pole:
            column = _free(design, column, phi1, frames)
    design[:, column] = 1.0
    kept = design[keep]
    rcond = np.finfo(np.float64).eps * max(kept.shape[0], kept.shape[1])
    coefficients = np.linalg.lstsq(kept, target, rcond=rcond)[0]
    out: FloatArray = kept @ coefficients - target
    return out


@compiled
def best_start(grid: FloatArray, u: FloatArray, keep: np.ndarray, target: FloatArray,
               dt: float, real_pole: bool, free: bool, zoh: bool = False) -> int:  # fmt: skip
    """The row of ``grid`` whose ``residual`` has the least sum of squares (the first such)."""
    best, index = np.inf, 0
    for row in range(grid.shape[0]):
        cost = np.sum(residual(grid[row], u, keep, target, dt, real_pole, free, zoh) ** 2)
        if cost < best:
            best, index = cost, row
    return index
