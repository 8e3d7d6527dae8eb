"""``scoring.score_spans`` of the batch path: every span, source and channel of a flight
reduced by the compiled kernels (``compare.batch_kernels``), then judged by the live rules
(``metrics.agreement_rows``' verdicts, ``noise.widened``'s bands)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from overplot.compare.batch_kernels import any_finite, span_figures, span_noise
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
    (scored,) = score_span_sets(
        flight, predicted, [spans], tolerances=tolerances, dt_s=dt_s, hold_s=hold_s
    )
    return scored


def score_span_sets(
    flight: Mapping[str, FloatArray],
    predicted: Mapping[str, Mapping[str, FloatArray]],
    sets: Sequence[Sequence[tuple[int, int]]],
    *,
    tolerances: Mapping[str, Tolerance],
    dt_s: float,
    hold_s: float = DIVERGENCE_HOLD_S,
) -> list[list[dict[str, dict[str, Agreement]]]]:
    """``score_spans_compiled`` of each set of spans (the spans of a set do not overlap: the
    whole flight, then its maneuvers), the flight's arrays stacked for the kernels once."""
    stacked = Stacked.of(flight, predicted)
    return score_stacked_sets(stacked, sets, tolerances=tolerances, dt_s=dt_s, hold_s=hold_s)


@dataclass(frozen=True)
class Stacked:
    """A flight's arrays as the kernels take them: a row a channel, a row a prediction
    (C-contiguous float64 matrices; the batch path writes them once, ``Stacked.of`` stacks
    dicts of arrays)."""

    sources: tuple[str, ...]  # every source scored (one may predict nothing)
    pairs: list[tuple[str, str]]  # (source, channel) of each prediction row
    names: list[str]  # the channel of each flight row
    measured: FloatArray
    guess: FloatArray

    @classmethod
    def of(
        cls,
        flight: Mapping[str, FloatArray],
        predicted: Mapping[str, Mapping[str, FloatArray]],
    ) -> Stacked:
        """``predicted``'s (source, channel) pairs in order, the flight's channels they
        name in order of first use, each stacked into a matrix."""
        pairs = [(s, c) for s, per in predicted.items() for c in per]
        names = list(dict.fromkeys(c for _, c in pairs))
        if not pairs:
            return cls(tuple(predicted), [], [], np.zeros((0, 0)), np.zeros((0, 0)))
        measured = np.vstack([np.asarray(flight[c], dtype=np.float64) for c in names])
        guess = np.vstack([np.asarray(predicted[s][c], dtype=np.float64) for s, c in pairs])
        return cls(tuple(predicted), pairs, names, measured, guess)


def score_stacked_sets(
    stacked: Stacked,
    sets: Sequence[Sequence[tuple[int, int]]],
    *,
    tolerances: Mapping[str, Tolerance],
    dt_s: float,
    hold_s: float = DIVERGENCE_HOLD_S,
) -> list[list[dict[str, dict[str, Agreement]]]]:
    """``score_span_sets`` of arrays already stacked (``Stacked``)."""
    if not stacked.pairs:
        return [[{s: {} for s in stacked.sources} for _ in spans] for spans in sets]
    cleaned = np.empty_like(stacked.measured)  # read only where span_noise wrote it
    return [_score_set(stacked, cleaned, spans, tolerances, dt_s, hold_s) for spans in sets]


def _score_set(
    stacked: Stacked, cleaned: FloatArray, spans: Sequence[tuple[int, int]],
    tolerances: Mapping[str, Tolerance], dt_s: float, hold_s: float,
) -> list[dict[str, dict[str, Agreement]]]:  # fmt: skip
    """One set's rows; ``cleaned``: the flight without its spikes (span_noise's, per set)."""
    out: list[dict[str, dict[str, Agreement]]] = [{s: {} for s in stacked.sources} for _ in spans]
    if not spans:
        return out
    pairs, names, measured, guess = stacked.pairs, stacked.names, stacked.measured, stacked.guess
    bounds = np.asarray(spans, dtype=np.int64).reshape(-1, 2)
    has = np.zeros((guess.shape[0], bounds.shape[0]), dtype=np.bool_)
    any_finite(guess, bounds[:, 0].copy(), bounds[:, 1].copy(), has)  # any prediction
    span_at, pair_at = np.nonzero(has.T)  # span-major, then the pairs in order
    source = pair_at.astype(np.int64)
    channel = np.array([names.index(c) for _, c in pairs], dtype=np.int64)[pair_at]
    first, end = bounds[span_at, 0].copy(), bounds[span_at, 1].copy()
    stats = np.zeros((source.size, 5))
    span_noise(measured, guess, channel, source, first, end, cleaned, stats)
    of_pair = [tolerances.get(c) for _, c in pairs]
    tols = [of_pair[j] for j in pair_at.tolist()]
    band = np.array([
        widened(max(t.abs, t.rel * peak) if t is not None else math.inf, noise)
        for t, noise, peak in zip(tols, stats[:, 2].tolist(), stats[:, 3].tolist(), strict=True)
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
    judged = iter(_agreements(stats[go], figures[go], band[go], dt_s, hold_s))
    rows = zip(pair_at.tolist(), span_at.tolist(), kept.tolist(), strict=True)
    for r, (pair, span, has_samples) in enumerate(rows):  # Python numbers: no scalar boxing
        s, c = pairs[pair]
        if has_samples:
            scored = next(judged)
        else:  # nothing to compare: the live rule's own row
            a, b = int(first[r]), int(end[r])
            (scored,) = agreement_rows(
                measured[channel[r], a:b][None, :], guess[source[r], a:b][None, :],
                dt_s=dt_s, tolerances=[tols[r]], hold_s=hold_s,
            )  # fmt: skip
        out[span][s][c] = scored
    return out


def _agreements(
    stats: FloatArray, figures: FloatArray, band: FloatArray, dt_s: float, hold_s: float
) -> list[Agreement]:
    """Each row's ``Agreement`` from the kernels' figures, judged as ``agreement_rows``:
    all rows at once, the loop only builds them (from Python numbers, ``tolist``)."""
    spiked, kept, noise, peak, diverged = stats.T
    lost = diverged > 0
    with np.errstate(invalid="ignore"):
        moved = lost | np.where(np.isfinite(noise), peak > EXCITED_SIGMA * noise, peak > 0.0)
    outside_s = figures[:, 6] * dt_s
    within = outside_s <= hold_s
    judged = moved | ~within  # a model that leaves a quiet flight is wrong all the same
    theil = np.where(judged[:, None], figures[:, :4], math.nan).tolist()
    columns = (figures[:, 4], figures[:, 5], band, outside_s, figures[:, 7], noise)
    rms, max_abs, tol, out_s, lag, noise_rms = (x.tolist() for x in columns)
    counts = kept.astype(np.int64).tolist(), spiked.astype(np.int64).tolist()
    flags = judged.tolist(), within.tolist(), moved.tolist()
    rows = []
    for r, (j, w, m) in enumerate(zip(*flags, strict=True)):
        verdict = NOT_EXCITED if not j else AGREES if w else DISAGREES
        tic, bias, variance, covariance = theil[r]
        rows.append(Agreement(
            tic, bias, variance, covariance, rms[r], max_abs[r], tol[r], out_s[r],
            w if j else None, lag[r], counts[0][r], noise_rms[r], m, verdict, counts[1][r],
        ))  # fmt: skip
    return rows
