"""The batch path's compiled metrics (``compare.batch_kernels``) against their numpy twins
(``telemetry.spikes``, ``compare.noise``, ``compare.metrics``, ``scoring.score_spans``) on
cases of known answer, and on spans with every kind of sample the live rules treat apart."""

import math

import numpy as np
import pytest

from overplot.compare import batch_kernels as k
from overplot.compare import batch_noise as bn
from overplot.compare.batch_scores import score_spans_compiled
from overplot.compare.metrics import best_lag_s
from overplot.compare.noise import noise_rms
from overplot.compare.scoring import score_spans
from overplot.lti.card import Tolerance
from overplot.telemetry.spikes import find_spikes
from score_rows import assert_same_scores

DT_S = 0.025


def test_a_spike_on_a_smooth_trace_is_found_where_it_was_put() -> None:
    t = np.arange(400) * DT_S
    y = np.sin(2 * np.pi * 0.3 * t)
    y[[100, 250]] += 2.5
    y[300] = np.nan
    found = bn.spikes_of(y)
    assert np.flatnonzero(found).tolist() == [100, 250]
    assert found.tolist() == find_spikes(y).tolist()


def test_spikes_of_random_traces_are_the_live_rules() -> None:
    rng = np.random.default_rng(17)
    for trial in range(60):
        n = int(rng.integers(8, 3000))
        t = np.arange(n) * DT_S
        y = np.sin(2 * np.pi * rng.uniform(0.1, 2) * t) + rng.uniform(0, 0.05) * rng.normal(size=n)
        if trial % 3 == 0:
            y = np.round(y * 20) / 20  # quantized: a MAD of 0, the floor decides
        if trial % 4 == 0:
            y[:] = 0.3  # constant
        hits = rng.integers(0, n, int(rng.integers(0, 8)))
        y[hits] += rng.choice([-1, 1], hits.size) * rng.uniform(0.01, 3, hits.size)
        y[rng.random(n) < 0.02] = np.nan
        assert bn.spikes_of(y).tolist() == find_spikes(y).tolist(), trial


def test_the_noise_of_alternating_samples_is_closed_form() -> None:
    sigma = 0.3
    x = sigma * (-1.0) ** np.arange(200)  # second differences all +-4 sigma
    assert math.isclose(bn.noise_of(x), 4 * sigma / math.sqrt(6), rel_tol=1e-14)
    assert math.isclose(bn.noise_of(x), noise_rms(x), rel_tol=1e-14)
    assert math.isnan(bn.noise_of(x[:5]))


def lag_of(flight: np.ndarray, predicted: np.ndarray) -> float:
    """``span_figures``' lag of one span over the two whole traces."""
    one = np.array([0], dtype=np.int64)
    out = np.zeros((1, 8))
    end = np.array([flight.size], dtype=np.int64)
    band = np.array([math.inf])
    top = round(0.5 / DT_S)
    k.span_figures(
        flight[None, :], predicted[None, :], one, one, one * 0, end, band, top, DT_S, out
    )
    return float(out[0, 7])


def test_a_delayed_prediction_has_its_delay_as_lag() -> None:
    t = np.arange(800) * DT_S
    flight = np.sin(2 * np.pi * 0.4 * t) * np.exp(-0.1 * t)
    predicted = np.roll(flight, -3)  # the flight three ticks behind the prediction
    lag = lag_of(flight[:-3], predicted[:-3])
    assert math.isclose(lag, 3 * DT_S)
    assert math.isclose(lag, best_lag_s(flight[:-3], predicted[:-3], DT_S))


def test_the_lag_of_short_and_random_spans_is_numpys() -> None:
    rng = np.random.default_rng(3)
    # from 22 samples: in fewer the lags +-(n - 1) overlap on one sample, both scored +-1
    # but for the rounding of the running sums of squares (the same tie numpy breaks by its own)
    for n in (22, 40, 41, 42, 43, 100, 1000, 5000):
        for shift in (-7, 0, 4):
            flight = np.cumsum(rng.normal(size=n + 10))  # a random walk, shifted
            predicted = np.roll(flight, shift)[5 : n + 5]
            flight = flight[5 : n + 5]
            assert lag_of(flight, predicted) == best_lag_s(flight, predicted, DT_S), (n, shift)


def test_spans_score_as_the_numpy_rows() -> None:
    rng = np.random.default_rng(7)
    n = 3000
    t = np.arange(n) * DT_S
    flight = {
        "q": np.sin(t) + 0.01 * rng.normal(size=n),
        "nz": np.round(np.cos(0.7 * t) * 40) / 40,  # quantized
        "beta": 0.002 * rng.normal(size=n),  # not excited
    }
    flight["q"][[500, 1700]] += 1.0  # spikes
    flight["q"][900:905] = np.nan  # a dropout
    predicted = {
        "linear": {c: v + 0.05 * np.sin(3 * t) for c, v in flight.items()},
        "other": {"q": 1.3 * flight["q"], "nz": np.full(n, np.nan)},
    }
    predicted["linear"]["nz"][2000:2100] = np.inf  # diverged past the largest float
    predicted["other"]["nz"][10:20] = 0.0  # compared on ten ticks only
    predicted["other"]["q"][0:400] = np.nan  # nothing to compare in the first span
    tolerances = {"q": Tolerance(abs=0.05, rel=0.1), "nz": Tolerance(abs=0.02, rel=0.05)}
    spans = [(0, 400), (400, 1000), (1000, 2600), (2600, n), (0, n)]
    want = score_spans(flight, predicted, spans, tolerances=tolerances, dt_s=DT_S)
    got = score_spans_compiled(flight, predicted, spans, tolerances=tolerances, dt_s=DT_S)
    assert_same_scores(want, got)


def test_the_restarted_peak_is_a_running_maximum_per_stretch() -> None:
    rng = np.random.default_rng(7)
    x = np.abs(rng.normal(size=500))
    restarts = np.array([0, 3, 4, 100, 250, 499], dtype=np.int64)
    want = np.concatenate([
        np.maximum.accumulate(x[a:b])
        for a, b in zip(restarts, [*restarts[1:], x.size], strict=True)
    ])  # fmt: skip
    np.testing.assert_array_equal(k.restarted_peak(x, restarts), want)


def test_spikes_and_noise_of_traces_near_overflow_are_the_live_rules() -> None:
    """Samples near the largest double: residuals and their deviations from the median
    overflow to inf in places, which the medians leave out (counted apart from the finite
    samples they came from)."""
    rng = np.random.default_rng(23)
    for trial in range(40):
        n = int(rng.integers(8, 600))
        y = np.clip(rng.normal(size=n), -5, 5) * 10.0 ** rng.uniform(306, 307.2)
        y[rng.random(n) < 0.3] *= -1e-300  # tiny beside the huge: a median among them
        y[rng.random(n) < 0.05] = np.nan
        with np.errstate(over="ignore", invalid="ignore"):  # the overflows are the case
            spikes, live = find_spikes(y), noise_rms(y)
        assert bn.spikes_of(y).tolist() == spikes.tolist(), trial
        ours = bn.noise_of(y)
        assert (math.isnan(live) and math.isnan(ours)) or ours == live, trial


def test_spikes_and_noise_of_long_traces_are_the_live_rules() -> None:
    """Traces long enough for the bracketed selections and the MAD's bracket (an hour's
    channel is 144,000 samples): quantized, heavy-tailed, spiked, with NaN runs."""
    rng = np.random.default_rng(31)
    for trial in range(6):
        n = int(rng.integers(5_000, 40_000))
        t = np.arange(n) * DT_S
        y = np.sin(2 * np.pi * 0.2 * t) + 0.01 * rng.standard_t(3, size=n)
        if trial % 2:
            y = np.round(y * 200) / 200  # quantized: ties at the medians
        hits = rng.integers(0, n, 40)
        y[hits] += rng.choice([-1, 1], hits.size) * rng.uniform(0.05, 3, hits.size)
        y[int(rng.integers(0, n - 100)) :][:100] = np.nan
        assert bn.spikes_of(y).tolist() == find_spikes(y).tolist(), trial
        assert bn.noise_of(y) == pytest.approx(noise_rms(y), rel=1e-12), trial
