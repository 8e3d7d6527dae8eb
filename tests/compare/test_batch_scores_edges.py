"""The batch path's compiled scores (``batch_scores.score_spans_compiled``) against the live
path's numpy rows (``scoring.score_spans``) on the traces the kernels' loops treat apart:
constant traces, runs of NaN, spans of one to three samples, a prediction of zeros, spans
of random length and content; and the metrics document's channels."""

import json
import math

import numpy as np

from overplot.compare.batch_scores import score_span_sets, score_spans_compiled
from overplot.compare.metrics import NOT_EXCITED, Agreement
from overplot.compare.scoring import document, score_spans
from overplot.lti.card import Tolerance
from score_rows import assert_same_scores

DT_S = 0.025
TOLERANCES = {"q": Tolerance(abs=0.05, rel=0.1), "nz": Tolerance(abs=0.02, rel=0.05)}


def both(flight: dict[str, np.ndarray], predicted: dict[str, dict[str, np.ndarray]],
         spans: list[tuple[int, int]], **options: tuple[str, ...]) -> None:  # fmt: skip
    want = score_spans(flight, predicted, spans, tolerances=TOLERANCES, dt_s=DT_S)
    got = score_spans_compiled(flight, predicted, spans, tolerances=TOLERANCES, dt_s=DT_S)
    assert_same_scores(want, got, **options)


def test_constant_traces_zero_predictions_and_nan_runs() -> None:
    n = 600
    t = np.arange(n) * DT_S
    q = np.sin(2 * t)
    q[100:160] = np.nan  # a dropout
    flight = {"q": q, "nz": np.full(n, 0.25), "beta": np.zeros(n)}
    predicted = {
        "linear": {"q": np.zeros(n), "nz": np.full(n, 0.25), "beta": np.zeros(n)},
        "other": {"q": 0.9 * np.sin(2 * t + 0.1), "nz": np.full(n, 0.3), "beta": 0.01 * t},
    }
    predicted["other"]["q"][300:420] = np.nan  # the prediction's own gap
    spans = [(0, n), (90, 170), (100, 160), (150, 450), (0, 8)]
    both(flight, predicted, spans)


def test_spans_of_one_to_three_samples() -> None:
    rng = np.random.default_rng(11)
    n = 40
    flight = {"q": rng.normal(size=n), "nz": np.round(rng.normal(size=n), 1)}
    predicted = {"linear": {c: v + 0.1 * rng.normal(size=n) for c, v in flight.items()}}
    flight["q"][20] = np.nan
    spans = [(0, 1), (5, 7), (10, 13), (19, 21), (20, 21), (37, 40)]
    # two centred samples correlate exactly +-1 at the lags -1 and +1: a tie numpy's FFT
    # breaks by its rounding; the lag's own test (test_batch_kernels) holds longer spans
    both(flight, predicted, spans, unjudged=("lag_s",))


def test_random_spans_and_content() -> None:
    rng = np.random.default_rng(5)
    n = 5000
    walk = np.cumsum(rng.normal(size=n)) * 0.05
    flight = {"q": walk + 0.01 * rng.normal(size=n), "nz": np.sin(np.arange(n) * 0.01)}
    flight["q"][rng.random(n) < 0.01] = np.nan
    flight["nz"][rng.integers(0, n, 12)] += 3.0  # spikes
    predicted = {
        "linear": {"q": np.roll(walk, 2), "nz": 1.05 * flight["nz"]},
        # a constant other than 0 has no lag the two can agree on: scaled, its mean is off by
        # numpy's rounding, and the centred trace's "lag" that rounding's (the kernels centre
        # about the first sample: exactly 0, no lag)
        "other": {"q": np.zeros(n), "nz": np.full(n, np.nan)},
    }
    predicted["other"]["nz"][1000:1050] = 0.0
    cuts = np.unique(rng.integers(0, n, 40))  # spans of one call do not overlap (the batch
    spans = [(int(a), int(b)) for a, b in zip(cuts[:-1:2], cuts[1::2], strict=False)]
    both(flight, predicted, spans)  # path scores the whole flight in a call of its own)
    both(flight, predicted, [(0, n)])


def test_the_documents_channels_are_the_agreements_with_null_for_no_number() -> None:
    fields = (
        "tic", "rms", "max_abs", "within_tolerance", "tolerance", "bias_proportion",
        "variance_proportion", "covariance_proportion", "lag_s", "noise_rms", "excited",
        "verdict", "spikes_excluded",
    )  # fmt: skip
    nan, inf = math.nan, math.inf
    rows = {
        "q": Agreement(0.1, 0.2, 0.3, 0.5, 0.01, 0.05, inf, 0.25, True, -0.025, 40, 0.001),
        "nz": Agreement(
            nan, nan, nan, nan, nan, nan, 2, nan, None, nan, 0, nan, False, NOT_EXCITED, 3
        ),
    }
    doc = document(testpoint="TP", init_t=None, initializations=(), frames=40, events=(),
                   whole={"linear": rows}, maneuvers=())  # fmt: skip
    for c, a in rows.items():
        want = {
            key: None if isinstance(v, float) and not math.isfinite(v) else v
            for key, v in a.to_dict().items()
            if key in fields
        }
        assert list(doc["channels"][c]) == list(fields)
        assert json.dumps(doc["channels"][c]) == json.dumps({k: want[k] for k in fields})


def test_sets_of_spans_score_each_as_alone() -> None:
    rng = np.random.default_rng(21)
    n = 2000
    flight = {"q": np.cumsum(rng.normal(size=n)) * 0.02, "nz": np.sin(np.arange(n) * 0.02)}
    flight["q"][[300, 1200]] += 2.0  # spikes: each set cleans the flight its own way
    predicted = {"linear": {c: 0.95 * v + 0.01 for c, v in flight.items()}}
    sets = [[(0, n)], [(100, 700), (900, 1500), (1600, 1990)], []]
    options = {"tolerances": TOLERANCES, "dt_s": DT_S}
    together = score_span_sets(flight, predicted, sets, **options)
    assert len(together) == len(sets)
    for spans, got in zip(sets, together, strict=True):
        want = score_spans(flight, predicted, spans, **options)
        assert_same_scores(want, got)
