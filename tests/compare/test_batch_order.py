"""The batch kernels' order statistics (``compare.batch_order``) against numpy's sorts: the
same values, on traces that defeat a sampled bracket (sorted either way, a few values many
times each, gaps of NaN) and on short ones."""

import math

import numpy as np
import pytest

from overplot.compare import batch_order as o


def traces(seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    out = []
    for n in (1, 2, 7, 8, 255, 256, 1001, 4095, 4096, 5000, 30_011):
        out += [
            rng.normal(size=n),
            np.round(rng.normal(size=n) * 2) / 4,  # a few values, many times each
            rng.integers(0, 2, size=n).astype(float),
            np.sort(rng.normal(size=n)),
            np.sort(rng.normal(size=n))[::-1].copy(),
            np.round(np.cumsum(rng.normal(size=n))),  # a quantized random walk
            np.full(n, 0.5),
        ]
    for x in out[::3]:
        x[rng.random(x.size) < 0.2] = np.nan
    return out


@pytest.mark.parametrize("seed", range(3))
def test_order_pairs_and_medians_are_numpys(seed: int) -> None:
    rng = np.random.default_rng(50 + seed)
    for x in traces(seed):
        finite = np.sort(x[np.isfinite(x)])
        if not finite.size:
            continue
        before = x.copy()
        ranks = {0, finite.size - 1, finite.size // 2, int(rng.integers(0, finite.size))}
        for j in sorted(ranks):
            assert o.order_pair(x, j) == (finite[j], finite[min(j + 1, finite.size - 1)])
        assert o.median(x) == np.median(finite)
        np.testing.assert_array_equal(x, before)  # left as it was


def test_no_samples_no_median() -> None:
    assert math.isnan(o.median(np.array([np.nan, np.nan])))


def test_every_rank_of_a_trace_large_enough_to_bracket() -> None:
    # every j: among them those whose j + 1-th sample is just past a bracket (found apart)
    rng = np.random.default_rng(9)
    n = o.SELECTED_BELOW + 904
    for x in (rng.normal(size=n), np.round(rng.normal(size=n) * 8) / 8):
        x[rng.random(n) < 0.05] = np.nan
        finite = np.sort(x[np.isfinite(x)])
        got = [o.order_pair(x, j) for j in range(finite.size)]
        want = [(finite[j], finite[min(j + 1, finite.size - 1)]) for j in range(finite.size)]
        assert got == want


def test_finite_count_is_numpys() -> None:
    rng = np.random.default_rng(5)
    for n in range(0, 40):
        x = rng.normal(size=n) * 10.0 ** rng.uniform(-300, 308, n)
        x[rng.random(n) < 0.2] = np.nan
        x[rng.random(n) < 0.1] = np.inf
        x[rng.random(n) < 0.1] = -np.inf
        assert o.finite_count(x) == np.count_nonzero(np.isfinite(x))
        assert o.median(x) == np.median(x[np.isfinite(x)]) if np.isfinite(x).any() else True


@pytest.mark.parametrize("seed", range(3))
def test_the_median_bracket_holds_the_median(seed: int) -> None:
    """``median_bracket`` is a pair of bounds about ``np.median`` (ties, NaN, +-inf, sorted
    either way, all equal, near overflow), and near it on plain noise."""
    rng = np.random.default_rng(80 + seed)
    huge = [np.clip(t, -4, 4) * (1.7e308 / 4) for t in traces(seed + 9)]  # sums overflow
    for x in [*traces(seed), *huge]:
        x = x.copy()
        x[rng.random(x.size) < 0.02] = rng.choice([np.inf, -np.inf])
        finite = x[np.isfinite(x)]
        low, high = o.median_bracket(x, finite.size)
        if finite.size:
            with np.errstate(over="ignore"):
                middle = np.median(finite)
            assert low <= middle <= high
            if np.isfinite(middle):  # the median among the bracket's samples: numpy's
                assert o.median_within(x, finite.size, low, high) == middle
    for n in range(1, 9):  # too few samples: no bracket
        assert o.median_bracket(rng.normal(size=n), n) == (-math.inf, math.inf)
    noise = np.abs(rng.normal(size=20_000))
    low, high = o.median_bracket(noise, noise.size)
    assert 0.7 * np.median(noise) < low <= np.median(noise) <= high < 1.4 * np.median(noise)


def test_infinite_samples_are_not_ranked() -> None:
    """An overflowed sample (+-inf) is left out as NaN is, in the bracketed path too."""
    rng = np.random.default_rng(9)
    for n in (300, 30_000):
        x = rng.normal(size=n)
        x[rng.random(n) < 0.02] = -np.inf
        x[rng.random(n) < 0.02] = np.inf
        assert o.median(x) == np.median(x[np.isfinite(x)])


@pytest.mark.parametrize("seed", range(2))
def test_every_rank_near_an_end_is_numpys(seed: int) -> None:
    # the ranks the tail pass takes (within TAIL_BELOW of either end) and the first past them
    for x in traces(seed):
        x[:: max(1, x.size // 5)] = np.inf  # an infinite sample is no sample
        finite = np.sort(x[np.isfinite(x)])
        n = finite.size
        edge = range(min(n, o.TAIL_BELOW + 1))
        for j in sorted({*edge, *(n - 1 - k for k in edge)}):
            want = (finite[j], finite[min(j + 1, n - 1)])
            assert o.order_pair(x, j) == want, (x.size, j)  # 0.0 and -0.0 in either order
        if n:  # a long trace's median among its bracket's samples, the infinite ones outside
            assert o.median(x) == np.median(finite), x.size


def test_the_samples_sort_is_numpys() -> None:
    # by insertion below SORTED_BY_INSERTION, numba's sort from it: both sides of the switch
    rng = np.random.default_rng(11)
    for n in range(o.SORTED_BY_INSERTION + 8):
        for x in (rng.normal(size=n), np.round(rng.normal(size=n)), np.arange(n)[::-1] * 1.0):
            got = x.copy()
            o._sort(got)
            np.testing.assert_array_equal(got, np.sort(x))
