"""The row-wise metrics (``metrics.agreement_rows``, ``telemetry.rows``): many spans at once
give each span's own figures, and the row statistics are numpy's own."""

import math

import numpy as np

from overplot.compare.metrics import agreement, agreement_rows
from overplot.lti.card import Tolerance
from overplot.telemetry.rows import compact, finite_sorted, longest_runs, row_median, row_percentile
from overplot.telemetry.spikes import find_spikes, spike_rows


def _traces(seed: int, rows: int) -> tuple[list[np.ndarray], list[np.ndarray]]:
    rng = np.random.default_rng(seed)
    measured, predicted = [], []
    for k in range(rows):
        n = int(rng.integers(5, 240))
        t = np.arange(n) * 0.025
        m = np.sin(3.0 * t) * rng.uniform(0.0, 2.0) + 0.01 * rng.normal(size=n)
        m[rng.integers(2, n - 2)] += 4.0  # a spike
        p = np.sin(3.0 * (t - 0.05)) * rng.uniform(0.0, 2.0)
        if k % 4 == 0:
            p[rng.random(n) < 0.1] = np.nan
        measured.append(m)
        predicted.append(p)
    return measured, predicted


def _padded(rows: list[np.ndarray]) -> np.ndarray:
    out = np.full((len(rows), max(r.size for r in rows)), np.nan)
    for i, r in enumerate(rows):
        out[i, : r.size] = r
    return out


def test_many_spans_at_once_are_each_spans_own() -> None:
    measured, predicted = _traces(3, 24)
    tolerances = [Tolerance(0.1, 0.1) if i % 3 else None for i in range(24)]
    together = agreement_rows(
        _padded(measured), _padded(predicted), dt_s=0.025, tolerances=tolerances
    )
    for m, p, tol, got in zip(measured, predicted, tolerances, together, strict=True):
        alone = agreement(m, p, dt_s=0.025, tolerance=tol).to_dict()
        for key, value in got.to_dict().items():
            if isinstance(value, float):
                assert (math.isnan(value) and math.isnan(alone[key])) or math.isclose(
                    value, alone[key], rel_tol=1e-9, abs_tol=1e-12
                ), key
            else:
                assert value == alone[key], key


def test_spikes_of_many_traces_are_each_traces_own() -> None:
    measured, _ = _traces(5, 16)
    found = spike_rows(_padded(measured))
    for i, m in enumerate(measured):
        assert np.array_equal(found[i, : m.size], find_spikes(m))
        assert not found[i, m.size :].any()


def test_row_statistics_are_numpys() -> None:
    rng = np.random.default_rng(7)
    x = rng.normal(size=(30, 41))
    x[rng.random(x.shape) < 0.3] = np.nan
    ordered, count = finite_sorted(x)
    median = row_median(x)
    for q in (0.5, 50.0, 99.5):
        got = row_percentile(ordered, count, q)
        for i, row in enumerate(x):
            kept = row[np.isfinite(row)]
            assert got[i] == np.percentile(kept, q)
            assert median[i] == np.median(kept)
    moved, n = compact(np.isfinite(x), x)
    flags = rng.random(x.shape) < 0.6
    runs = longest_runs(flags)
    for i, row in enumerate(x):
        assert np.array_equal(moved[i, : n[i]], row[np.isfinite(row)])
        lengths = [len(r) for r in "".join("1" if f else " " for f in flags[i]).split()]
        assert runs[i] == max(lengths, default=0)
