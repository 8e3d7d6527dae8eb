"""The second-order fit's compiled residual against the numpy formulation it replaced: the
basis modes discretized by ``hold.triangle_hold`` (scipy's ``expm`` of Van Loan's block), or
by scipy's zero-order hold (``cont2discrete``), their forced and free responses by explicit
state recursion, the linear part by numpy's ``lstsq``."""

import math

import numpy as np
import pytest
from scipy.signal import cont2discrete

from overplot.analysis.hold import triangle_hold
from overplot.analysis.mode_kernels import best_start, design_columns, residual
from overplot.lti.statespace import StateSpace

DT_S = 0.025
RNG = np.random.default_rng(7)
U = np.convolve(RNG.standard_normal(400), np.ones(8) / 8.0, mode="same")
Y = np.cumsum(RNG.standard_normal(400)) * 0.1
U2 = np.column_stack([U, np.convolve(RNG.standard_normal(400), np.ones(5) / 5.0, mode="same")])


def reference_design(u: np.ndarray, wn: float, zeta: float, pole: float | None,
                     free: bool, zoh: bool = False) -> np.ndarray:  # fmt: skip
    """The design's columns, by blocks: forced states (``x[k] = phi x[k-1] + now u[k-1] +
    following u[k]``) of each input (``u``'s columns), with the real pole an integrator's too
    (the spiral), free ones (``phi^k e_j``, not the integrator's: the constant), a
    constant."""
    blocks = [(np.array([[0.0, 1.0], [-(wn**2), -2.0 * zeta * wn]]), np.array([[0.0], [1.0]]))]
    if pole is not None:
        blocks += [(np.array([[-pole]]), np.array([[1.0]])), (np.zeros((1, 1)), np.ones((1, 1)))]
    forced: list[np.ndarray] = []
    freed: list[np.ndarray] = []
    for column in u.T:
        for a, b in blocks:
            forced.append(_forced(column, a, b, zoh))
    for index, (a, b) in enumerate(blocks):
        n = a.shape[0]
        if index == 2:
            continue
        phi = _discrete(a, b, zoh)[0]
        for j in range(n):
            start = np.eye(n)[:, j]
            freed.append(np.array([np.linalg.matrix_power(phi, k) @ start for k in range(len(u))]))
    columns = forced + (freed if free else []) + [np.ones((len(u), 1))]
    return np.hstack(columns)


def _discrete(a: np.ndarray, b: np.ndarray, zoh: bool) -> tuple[np.ndarray, ...]:
    """``phi``, ``now``, ``following`` of one block under the hold."""
    n = a.shape[0]
    if zoh:
        phi, gamma = cont2discrete((a, b, np.eye(n), np.zeros((n, 1))), DT_S, "zoh")[:2]
        return phi, gamma[:, 0], np.zeros(n)
    names = [f"x{i}" for i in range(n)]
    held = triangle_hold(StateSpace(a, b, np.eye(n), np.zeros((n, 1)), states=names,
                                    inputs=["u"], outputs=names), DT_S)  # fmt: skip
    return held.A, held.B[:, 0], held.B[:, 1]


def _forced(u: np.ndarray, a: np.ndarray, b: np.ndarray, zoh: bool) -> np.ndarray:
    phi, now, following = _discrete(a, b, zoh)
    x, previous, states = np.zeros(a.shape[0]), 0.0, []
    for value in u:
        x = phi @ x + now * previous + following * value
        states.append(x)
        previous = value
    return np.array(states)


@pytest.mark.parametrize("inputs", [1, 2])
@pytest.mark.parametrize("zoh", [False, True])
@pytest.mark.parametrize("real_pole", [False, True])
@pytest.mark.parametrize("free", [False, True])
@pytest.mark.parametrize(("wn", "zeta", "pole"), [(0.3, -0.5, 0.05), (3.0, 0.4, 2.0),
                                                  (30.0, 2.0, 100.0), (5.0, 1.0, 5.0)])  # fmt: skip
def test_the_residual_is_the_numpy_formulations(
    wn: float, zeta: float, pole: float, real_pole: bool, free: bool, zoh: bool, inputs: int
) -> None:
    keep = np.ones(U.size, dtype=bool)
    keep[[5, 100, 101]] = False  # NaN samples of a trace are left out
    u = np.ascontiguousarray(U2[:, :inputs])
    design = reference_design(u, wn, zeta, pole if real_pole else None, free, zoh)[keep]
    assert design.shape[1] == design_columns(real_pole, free, inputs)
    expected = design @ np.linalg.lstsq(design, Y[keep], rcond=None)[0] - Y[keep]
    x = np.array([math.log(wn), zeta, math.log(pole)][: 3 if real_pole else 2])
    got = residual(x, u, keep, Y[keep], DT_S, real_pole, free, zoh)
    scale = float(np.max(np.abs(Y)))
    np.testing.assert_allclose(got, expected, rtol=0.0, atol=1e-9 * scale)


def test_the_best_start_is_the_least_sum_of_squares_of_the_grid() -> None:
    keep = np.ones(U.size, dtype=bool)
    grid = np.array([[math.log(wn), zeta] for wn in (0.5, 2.0, 8.0) for zeta in (0.1, 0.7)])
    u = U.reshape(-1, 1)
    costs = [float(np.sum(residual(x, u, keep, Y, DT_S, False, True, False) ** 2)) for x in grid]
    assert best_start(grid, u, keep, Y, DT_S, False, True, False) == int(np.argmin(costs))
