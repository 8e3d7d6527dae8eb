"""``scoring.score_spans`` of the batch path: every span, source and channel of a flight
reduced by the compiled kernels (``compare.batch_kernels``), then judged by the live rules
(``metrics.agreement_rows``' verdicts, ``noise.widened``'s bands)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from overplot.compare.batch_kernels import span_figures, span_noise
from overplot.compare.detectors import DIVERGENCE_HOLD_S
from overplot.compare.metrics import (
    AGREES,
    DISAGREES,
    LAG_WINDOW_S,
    NOT_EXCITED,
    Agreement,
    agreement_rows,
)
from overplot.compare.noise import EXCITED_SIGMA, widened
from overplot.lti.card import Tolerance
from overplot.lti.statespace import FloatArray


def score_spans_compiled(
    flight: Mapping[str, FloatArray],
    predicted: Mapping[str, Mapping[str, FloatArray]],
    spans: Sequence[tuple[int, int]],
    *,
    tolerances: Mapping[str, Tolerance],
    dt_s: float,
    hold_s: float = DIVERGENCE_HOLD_S,
) -> list[dict[str, dict[str, Agreement]]]:
    """``scoring.score_spans`` (the same rows, the same figures to rounding) by the kernels
    above; a row with no sample to compare is ``agreement_rows``' own (nothing to reduce)."""
    out: list[dict[str, dict[str, Agreement]]] = [{s: {} for s in predicted} for _ in spans]
    pairs = [(s, c) for s, per in predicted.items() for c in per]
    if not spans or not pairs:
        return out
    names = list(dict.fromkeys(c for _, c in pairs))
    measured = np.vstack([np.asarray(flight[c], dtype=np.float64) for c in names])
    guess = np.vstack([np.asarray(predicted[s][c], dtype=np.float64) for s, c in pairs])
    seen = np.zeros((guess.shape[0], guess.shape[1] + 1), dtype=np.int64)
    np.cumsum(np.isfinite(guess), axis=1, out=seen[:, 1:])
    bounds = np.asarray(spans, dtype=np.int64).reshape(-1, 2)
    has = seen[:, bounds[:, 1]] > seen[:, bounds[:, 0]]  # (pairs, spans): any prediction
    span_at, pair_at = np.nonzero(has.T)  # span-major, then the pairs in order
    source = pair_at.astype(np.int64)
    channel = np.array([names.index(pairs[j][1]) for j in pair_at], dtype=np.int64)
    first, end = bounds[span_at, 0].copy(), bounds[span_at, 1].copy()
    cleaned = np.full_like(measured, np.nan)
    stats = np.zeros((source.size, 5))
    span_noise(measured, guess, channel, source, first, end, cleaned, stats)
    tols = [tolerances.get(pairs[j][1]) for j in pair_at]
    band = np.array([
        widened(max(t.abs, t.rel * float(peak)) if t is not None else math.inf, float(noise))
        for t, noise, peak in zip(tols, stats[:, 2], stats[:, 3], strict=True)
    ])  # fmt: skip
    kept = stats[:, 1] > 0
    figures = np.zeros((source.size, 8))
    go = np.flatnonzero(kept)
    part = np.zeros((go.size, 8))
    top = round(LAG_WINDOW_S / dt_s)
    span_figures(
        cleaned, guess, channel[go], source[go], first[go], end[go], band[go], top, dt_s, part
    )
    figures[go] = part
    for r in range(source.size):
        s, c = pairs[pair_at[r]]
        a, b = int(first[r]), int(end[r])
        if not kept[r]:
            (scored,) = agreement_rows(
                measured[channel[r], a:b][None, :], guess[source[r], a:b][None, :],
                dt_s=dt_s, tolerances=[tols[r]], hold_s=hold_s,
            )  # fmt: skip
        else:
            scored = _agreement(stats[r], figures[r], float(band[r]), dt_s, hold_s)
        out[int(span_at[r])][s][c] = scored
    return out


def _agreement(
    stats: FloatArray, figures: FloatArray, band: float, dt_s: float, hold_s: float
) -> Agreement:
    """One row's ``Agreement`` from the kernels' figures, judged as ``agreement_rows``."""
    spiked, kept, noise, peak, diverged = stats.tolist()
    tic, bias, variance, covariance, rms, max_abs, longest, lag = figures.tolist()
    lost = diverged > 0
    moved = lost or (peak > EXCITED_SIGMA * noise if math.isfinite(noise) else peak > 0.0)
    outside_s = longest * dt_s
    within = outside_s <= hold_s
    judged = moved or not within
    if not judged:
        tic = bias = variance = covariance = math.nan
    return Agreement(
        tic=tic,
        bias_proportion=bias,
        variance_proportion=variance,
        covariance_proportion=covariance,
        rms=rms,
        max_abs=max_abs,
        tolerance=band,
        longest_outside_s=outside_s,
        within_tolerance=within if judged else None,
        lag_s=lag,
        frames=int(kept),
        noise_rms=noise,
        excited=moved,
        verdict=NOT_EXCITED if not judged else AGREES if within else DISAGREES,
        spikes_excluded=int(spiked),
    )
