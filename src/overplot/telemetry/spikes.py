"""Spikes: isolated samples that leave a smooth trace and come straight back.

The seed paper's sideslip trace carried such spikes ("the result of noisy aircraft
measurements"); one 2.5 deg spike weighs in a least-squares fit as much as thousands of
samples of ordinary noise, so they are found and excluded before any estimation
(``analysis.outliers`` before an identification, ``compare.metrics`` before a verdict: one
rule, here, below both).

A sample is compared with the cubic through its four neighbours (two each side, itself left
out), ``y_hat[k] = (-y[k-2] + 4 y[k-1] + 4 y[k+1] - y[k+2]) / 6``. On a smooth trace the
difference is tiny (fourth-order in the sample interval); on noise it is about 1.4 times the
noise; a spike shows in full at its own sample (and at 2/3 of its size beside it). A sample is
a spike when its difference is the largest within two samples each side, exceeds both

- ``THRESHOLD_SIGMA`` times the robust scale of all the differences (1.4826 times their
  median absolute deviation, so a few spikes do not raise the scale they are judged by), and
- ``FLOOR_FRACTION`` of the trace's spread (noise-free data have a robust scale near zero),

and the sample jumps away from both neighbours, in the same direction, by more than
``RETURN_RATIO`` times the step between each neighbour and the next one out. The last test
tells a spike from a sharp corner of the signal itself: where a surface reverses at its rate
limit, or starts to move, the jumps beside the corner are no larger than the steps before
and after it (a corner is a change of slope, a spike a departure and a return).

Found spikes are replaced by the prediction and the search repeated, so that two spikes close
together are both found. The first and last two samples are never judged.

References
----------
F. R. Hampel, "The influence curve and its role in robust estimation", JASA 69, 1974 (the
median absolute deviation as a robust scale); R. K. Pearson, "Outliers in process modeling and
identification", IEEE TCST 10(1), 2002 (outlier identifiers for dynamic data).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from overplot.lti.statespace import FloatArray
from overplot.telemetry.rows import finite_sorted, row_median, row_percentile

THRESHOLD_SIGMA = 6.0
"""How many robust standard deviations make a spike (Gaussian noise: about 2e-9 per sample)."""
FLOOR_FRACTION = 0.02
"""The smallest spike, as a fraction of the trace's spread (0.5 to 99.5 percentile)."""
MAD_TO_SIGMA = 1.4826
"""The median absolute deviation of Gaussian noise times this is its standard deviation."""
RETURN_RATIO = 3.0
"""How much larger than the neighbouring steps the jumps to and from a spike must be."""
MAX_PASSES = 10


def leave_one_out_residual(y: FloatArray) -> FloatArray:
    """``y[k]`` minus the cubic through ``y[k-2], y[k-1], y[k+1], y[k+2]``; NaN at the ends."""
    residual = np.full(y.shape, np.nan)
    residual[..., 2:-2] = (
        y[..., 2:-2] - (-y[..., :-4] + 4.0 * y[..., 1:-3] + 4.0 * y[..., 3:-1] - y[..., 4:]) / 6.0
    )  # each row of a 2-D array on its own
    return residual


def _departs_and_returns(
    y: FloatArray, residual: FloatArray, ratio: float, row: NDArray[np.intp], k: NDArray[np.intp]
) -> NDArray[np.bool_]:
    """Whether ``y[row, k]`` (``k`` in 2..n-3) jumps from both neighbours in its residual's
    direction by more than ``ratio`` times the neighbours' own steps outward."""
    centre = y[row, k]
    before, after = centre - y[row, k - 1], centre - y[row, k + 1]
    outward = np.maximum(
        np.abs(y[row, k - 1] - y[row, k - 2]), np.abs(y[row, k + 2] - y[row, k + 1])
    )
    sign = np.sign(residual[row, k])
    jump = np.minimum(sign * before, sign * after)
    with np.errstate(invalid="ignore"):
        return jump > ratio * outward


def find_spikes(
    y: ArrayLike,
    *,
    threshold_sigma: float = THRESHOLD_SIGMA,
    floor_fraction: float = FLOOR_FRACTION,
    return_ratio: float = RETURN_RATIO,
) -> NDArray[np.bool_]:
    """Which samples of the trace ``y`` are spikes (module docstring). NaN samples are
    ignored and never reported."""
    trace = np.array(y, dtype=np.float64).reshape(1, -1)
    found = spike_rows(
        trace,
        threshold_sigma=threshold_sigma,
        floor_fraction=floor_fraction,
        return_ratio=return_ratio,
    )
    return found[0]  # type: ignore[no-any-return]


def spike_rows(
    traces: FloatArray,
    *,
    threshold_sigma: float = THRESHOLD_SIGMA,
    floor_fraction: float = FLOOR_FRACTION,
    return_ratio: float = RETURN_RATIO,
) -> NDArray[np.bool_]:
    """``find_spikes`` of each row of a 2-D array (NaN padding ends a shorter row), all rows
    at once: a pass that finds nothing in a row leaves it as it was."""
    trace = np.array(traces, dtype=np.float64)
    spikes = np.zeros(trace.shape, dtype=bool)
    ordered, count = finite_sorted(trace)
    active = count >= 8
    if not active.any():
        return spikes
    spread = row_percentile(ordered, count, 99.5) - row_percentile(ordered, count, 0.5)
    for _ in range(MAX_PASSES):
        residual = leave_one_out_residual(trace)
        judged = np.isfinite(residual)
        centre = row_median(residual)
        scale = MAD_TO_SIGMA * row_median(np.abs(residual - centre[:, None]))
        limit = np.maximum(threshold_sigma * scale, floor_fraction * spread)
        size = np.where(judged, np.abs(residual), 0.0)
        padded = np.pad(size, ((0, 0), (2, 2)))
        width = size.shape[1]
        neighbourhood = size.copy()  # the largest |residual| within two samples each side
        for i in (0, 1, 3, 4):
            np.maximum(neighbourhood, padded[:, i : i + width], out=neighbourhood)
        with np.errstate(invalid="ignore"):
            found = (
                (active & judged.any(axis=1))[:, None]
                & (size > limit[:, None])
                & (size >= neighbourhood)
            )
        row, k = np.nonzero(found)  # the few candidates: is each a departure and return?
        found[row, k] = _departs_and_returns(trace, residual, return_ratio, row, k)
        if not np.any(found):
            break
        spikes |= found
        trace = trace.copy()
        trace[found] -= residual[found]  # replaced by the prediction from the neighbours
    return spikes
