"""Statistics of many traces at once: each row of a 2-D array one trace, NaN samples (and the
padding of shorter rows, NaN too) left out, with numpy's own 1-D results (``np.median``,
``np.percentile``'s linear method) row by row. The metrics of every maneuver of a flight are
these reductions over one array, not one call per maneuver (``compare.metrics``)."""

from __future__ import annotations

from typing import Any

import numpy as np

from overplot.lti.statespace import FloatArray

IntArray = np.ndarray[Any, np.dtype[np.intp]]


def finite_sorted(x: FloatArray) -> tuple[FloatArray, IntArray]:
    """Each row sorted (NaN last) and its number of finite samples."""
    return np.sort(x, axis=-1), np.count_nonzero(np.isfinite(x), axis=-1)


def _at(s: FloatArray, index: IntArray) -> FloatArray:
    if s.shape[-1] == 0:  # rows of no samples
        return np.full(s.shape[:-1], np.nan)
    return np.take_along_axis(s, np.maximum(index, 0)[..., None], axis=-1)[..., 0]


def row_median(x: FloatArray) -> FloatArray:
    """``np.median`` of each row's finite samples (NaN for a row with none)."""
    s, n = finite_sorted(x)
    out = (_at(s, (n - 1) // 2) + _at(s, n // 2)) / 2.0
    return np.where(n > 0, out, np.nan)


def row_percentile(s: FloatArray, n: IntArray, q: float) -> FloatArray:
    """``np.percentile(row, q)`` (linear) of sorted rows ``s`` with ``n`` finite samples."""
    virtual = (n - 1) * (q / 100.0)
    lo = np.floor(virtual)
    t = virtual - lo
    a, b = _at(s, lo.astype(np.intp)), _at(s, np.minimum(lo.astype(np.intp) + 1, n - 1))
    diff = b - a
    out = np.where(t >= 0.5, b - diff * (1.0 - t), a + diff * t)  # numpy's _lerp
    return np.where(n > 0, out, np.nan)


def compact(mask: np.ndarray[Any, np.dtype[np.bool_]], *rows: FloatArray) -> list[Any]:
    """Each row's samples where ``mask`` holds moved to its front, in order (``x[mask]`` row
    by row), the rest filled with NaN; last, each row's count."""
    order = np.argsort(~mask, axis=-1, kind="stable")
    count = np.count_nonzero(mask, axis=-1)
    tail = np.arange(mask.shape[-1]) >= count[..., None]
    out: list[Any] = [np.where(tail, np.nan, np.take_along_axis(r, order, axis=-1)) for r in rows]
    return [*out, count]


def longest_runs(flags: np.ndarray[Any, np.dtype[np.bool_]]) -> IntArray:
    """The length of each row's longest run of True."""
    f = np.asarray(flags, dtype=bool)
    if f.shape[-1] == 0:
        return np.zeros(f.shape[:-1], dtype=np.intp)
    c = np.cumsum(f, axis=-1)
    reset = np.maximum.accumulate(np.where(f, 0, c), axis=-1)
    return np.max(c - reset, axis=-1)  # type: ignore[no-any-return]
