"""Scores: the agreement metrics of every channel and source over a span of paired frames
(a maneuver, or the whole run), and the ``--metrics-json`` document of DESIGN.md."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from overplot.compare.detectors import DIVERGENCE_HOLD_S, Event
from overplot.compare.maneuver import Maneuver
from overplot.compare.metrics import Agreement, agreement_rows
from overplot.compare.session import PairedFrame
from overplot.lti.card import Tolerance
from overplot.lti.statespace import FloatArray


def score(
    paired: Sequence[PairedFrame],
    *,
    channels: Sequence[str],
    sources: Sequence[str],
    tolerances: Mapping[str, Tolerance],
    dt_s: float,
    hold_s: float = DIVERGENCE_HOLD_S,
) -> dict[str, dict[str, Agreement]]:
    """``{source: {channel: Agreement}}`` over the given paired frames."""
    nan = float("nan")
    flight = {c: np.array([p.flight.get(c, nan) for p in paired]) for c in channels}
    predicted = {
        s: {c: np.array([p.predicted.get(s, {}).get(c, nan) for p in paired]) for c in channels}
        for s in sources
    }
    return score_arrays(flight, predicted, tolerances=tolerances, dt_s=dt_s, hold_s=hold_s)


def score_arrays(
    flight: Mapping[str, FloatArray],
    predicted: Mapping[str, Mapping[str, FloatArray]],
    *,
    tolerances: Mapping[str, Tolerance],
    dt_s: float,
    hold_s: float = DIVERGENCE_HOLD_S,
) -> dict[str, dict[str, Agreement]]:
    """``score`` of a span given as arrays: per channel the flight (measured minus trim),
    per source and channel the prediction, NaN where there was none (what ``score`` and the
    batch path, ``compare.batch``, both judge)."""
    size = next(iter(flight.values())).size if flight else 0
    return score_spans(
        flight, predicted, [(0, size)], tolerances=tolerances, dt_s=dt_s, hold_s=hold_s
    )[0]


def score_spans(
    flight: Mapping[str, FloatArray],
    predicted: Mapping[str, Mapping[str, FloatArray]],
    spans: Sequence[tuple[int, int]],
    *,
    tolerances: Mapping[str, Tolerance],
    dt_s: float,
    hold_s: float = DIVERGENCE_HOLD_S,
) -> list[dict[str, dict[str, Agreement]]]:
    """``score_arrays`` of each span ``(first, end)`` of the arrays, every span, source and
    channel one row of a single ``agreement_rows`` call."""
    width = max((b - a for a, b in spans), default=0)
    keys: list[tuple[int, str, str]] = []
    rows_m: list[FloatArray] = []
    rows_p: list[FloatArray] = []
    for index, (a, b) in enumerate(spans):
        for source, per in predicted.items():
            for channel, prediction in per.items():
                if not np.any(np.isfinite(prediction[a:b])):
                    continue
                keys.append((index, source, channel))
                rows_m.append(flight[channel][a:b])
                rows_p.append(prediction[a:b])
    out: list[dict[str, dict[str, Agreement]]] = [{s: {} for s in predicted} for _ in spans]
    if not keys:
        return out
    m = np.full((len(keys), width), np.nan)
    p = np.full((len(keys), width), np.nan)
    for r, (x, y) in enumerate(zip(rows_m, rows_p, strict=True)):
        m[r, : x.size], p[r, : y.size] = x, y
    tol = [tolerances.get(c) for _, _, c in keys]
    found = agreement_rows(m, p, dt_s=dt_s, tolerances=tol, hold_s=hold_s)
    for (index, source, channel), scored in zip(keys, found, strict=True):
        out[index][source][channel] = scored
    return out


def in_maneuver(paired: Sequence[PairedFrame], number: int) -> list[PairedFrame]:
    return [p for p in paired if p.maneuver == number]


def _brief(a: Agreement, isfinite: Any = math.isfinite) -> dict[str, Any]:
    """A channel's figures as the metrics JSON has them: ``tic`` and ``within_tolerance``
    null where the channel was not excited (``verdict`` ``not excited``); JSON has no
    infinity or NaN: an unbounded tolerance or an undefined figure is null. Written out
    field by field: a document's thousands of channels (an hour's maneuvers) at a tenth of
    the cost of a loop over the fields."""
    return {
        "tic": a.tic if isfinite(a.tic) else None,
        "rms": a.rms if isfinite(a.rms) else None,
        "max_abs": a.max_abs if isfinite(a.max_abs) else None,
        "within_tolerance": a.within_tolerance,
        "tolerance": a.tolerance if isfinite(a.tolerance) else None,
        "bias_proportion": a.bias_proportion if isfinite(a.bias_proportion) else None,
        "variance_proportion": a.variance_proportion if isfinite(a.variance_proportion) else None,
        "covariance_proportion": (
            a.covariance_proportion if isfinite(a.covariance_proportion) else None
        ),
        "lag_s": a.lag_s if isfinite(a.lag_s) else None,
        "noise_rms": a.noise_rms if isfinite(a.noise_rms) else None,
        "excited": a.excited,
        "verdict": a.verdict,
        "spikes_excluded": a.spikes_excluded,
    }


def metrics_document(
    *,
    testpoint: str,
    init_t: float | None,
    paired: Sequence[PairedFrame],
    events: Sequence[Event],
    maneuvers: Sequence[Maneuver],
    channels: Sequence[str],
    sources: Sequence[str],
    tolerances: Mapping[str, Tolerance],
    dt_s: float,
    initializations: Sequence[float] = (),
) -> dict[str, Any]:
    """The ``--metrics-json`` object: ``testpoint``, ``init_t`` (the last initialize),
    ``frames``, ``channels`` (the linear prediction over the whole run) and ``events`` as
    DESIGN.md fixes them; then ``initializations`` (the time of every initialize, in order),
    ``sources`` (every prediction) and ``maneuvers`` (each one scored on its own, with what
    ended it, ``halted_by``, and whether that cut it short, ``cut_short``: lost, too long,
    halted by an initialize or by the end of the data)."""

    def scores(span: Sequence[PairedFrame]) -> dict[str, dict[str, Agreement]]:
        return score(span, channels=channels, sources=sources, tolerances=tolerances, dt_s=dt_s)

    return document(
        testpoint=testpoint,
        init_t=init_t,
        initializations=initializations,
        frames=len(paired),
        events=events,
        whole=scores(paired),
        maneuvers=[(m, scores(in_maneuver(paired, m.number))) for m in maneuvers],
    )


def document(
    *,
    testpoint: str,
    init_t: float | None,
    initializations: Sequence[float],
    frames: int,
    events: Sequence[Event],
    whole: Mapping[str, Mapping[str, Agreement]],
    maneuvers: Sequence[tuple[Maneuver, Mapping[str, Mapping[str, Agreement]]]],
) -> dict[str, Any]:
    """The ``--metrics-json`` object from its scores: the whole run's and each maneuver's
    (``metrics_document``'s, the live path's, and the batch path's one format)."""
    primary = whole.get("linear", next(iter(whole.values()), {}))
    return {
        "testpoint": testpoint,
        "init_t": init_t,
        "initializations": list(initializations),
        "frames": frames,
        "channels": {c: _brief(a) for c, a in primary.items()},
        "events": [e.to_dict() for e in events],
        "sources": {s: {c: _brief(a) for c, a in per.items()} for s, per in whole.items()},
        "maneuvers": [
            {
                "number": m.number,
                "t_start": m.t_start,
                "t_end": m.t_end,
                "halted_by": m.halted_by,
                "cut_short": m.cut_short,
                "sources": {s: {c: _brief(a) for c, a in per.items()} for s, per in scored.items()},
            }
            for m, scored in maneuvers
        ],
    }
