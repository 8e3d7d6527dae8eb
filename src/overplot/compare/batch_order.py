"""Order statistics of the finite samples of a trace, for the batch path's kernels
(``compare.batch_kernels``): the same values as numpy's sorts and ``np.partition``, found in
about one pass over the samples, without copying the trace or reordering it.

The spikes' and the noise's medians and percentiles are most of the metrics' work: six a span
and pass, over an hour's maneuvers and the hour itself. A quickselect's partitions branch on
every sample, unpredictably (half the samples each way): some 13 ns a sample. Here, as in
Floyd and Rivest's select, a strided sample of the trace brackets the rank sought between
two of its values; one pass counts the samples below the bracket and gathers those inside it,
with no branch on a sample's side (which a processor cannot predict), and the bracket's
samples are narrowed again until they are few enough for a quickselect. A bracket that misses
(a trace ordered against the stride) falls back to the quickselect: exact either way.

Numba's on-disk cache of a kernel is not invalidated when a function it calls in another
module changes: after editing this module, delete the ``batch_kernels`` entries of
``__pycache__`` (``*.nbi``, ``*.nbc``) or touch ``batch_kernels.py``.
"""

from __future__ import annotations

import math

import numpy as np

from overplot.aircraft.compiled import compiled
from overplot.lti.statespace import FloatArray

SELECTED_BELOW = 4096  # too few to pay for the sample and the buffers: a quickselect
SAMPLES_PER_ROOT = 4  # the strided sample: this many times the square root of the samples
BRACKET_SIGMA = 3.0  # the bracket's half width, in the sample rank's standard deviations


@compiled
def _select(a: FloatArray, j: int) -> float:
    """The ``j``-th smallest of ``a``, ``a`` reordered around it (smaller before, larger
    after). Three-way partitions: numba's ``np.partition`` slows to quadratic on quantized
    data, whose residuals repeat a few values."""
    lo, hi = 0, a.size - 1
    while lo < hi:
        x, y, z = a[lo], a[(lo + hi) // 2], a[hi]
        pivot = max(min(x, y), min(max(x, y), z))  # the median of three
        lt, i, gt = lo, lo, hi
        while i <= gt:
            v = a[i]
            if v < pivot:
                a[i], a[lt] = a[lt], v
                lt += 1
                i += 1
            elif v > pivot:
                a[i], a[gt] = a[gt], v
                gt -= 1
            else:
                i += 1
        if j < lt:
            hi = lt - 1
        elif j > gt:
            lo = gt + 1
        else:
            return float(pivot)
    return float(a[j])


@compiled
def _finite(x: FloatArray, n: int) -> FloatArray:
    """The ``n`` finite samples of ``x``, in order (a copy)."""
    out = np.empty(n)
    k = 0
    for v in x:
        if math.isfinite(v):
            out[k] = v
            k += 1
    return out


@compiled
def _selected_pair(x: FloatArray, j: int, above: float) -> tuple[float, float]:
    """``order_pair`` by a quickselect of a finite copy; ``above``: the least sample above
    those of ``x``, the second of the pair when ``j`` is the last (NaN: none)."""
    part = x[np.isfinite(x)]
    lo = _select(part, j)
    if j + 1 < part.size:
        return lo, np.min(part[j + 1 :])
    return lo, lo if math.isnan(above) else above


@compiled
def order_pair(x: FloatArray, j: int) -> tuple[float, float]:
    """The ``j``-th and ``j + 1``-th smallest of the finite samples of ``x`` (the second
    clipped to the largest); ``x`` is left as it is. ``j`` below the number of samples."""
    if x.size < SELECTED_BELOW:
        return _selected_pair(x, j, math.nan)
    src = x
    n = int(np.count_nonzero(np.isfinite(x)))
    above = math.nan  # the least sample above the samples in ``src`` (NaN: none)
    while n >= SELECTED_BELOW:
        m = SAMPLES_PER_ROOT * int(math.sqrt(n))
        stride = max(1, src.size // m)
        strided = src[::stride]
        sample = _finite(strided, int(np.count_nonzero(np.isfinite(strided))))
        sample.sort()
        if sample.size < 2:
            break
        rank = (j + 0.5) * sample.size / n
        half = BRACKET_SIGMA * math.sqrt(sample.size) + 1.0
        lo_v = sample[max(0, int(rank - half))]
        hi_v = sample[min(sample.size - 1, int(rank + half))]
        inside = np.empty(src.size + 1)
        below, count, over, least = 0, 0, 0, math.inf
        for v in src:  # no branch at all (NaN is counted nowhere): six times the speed
            below += v < lo_v
            over += v > hi_v
            least = min(least, v if v > hi_v else math.inf)
            inside[count] = v  # kept only if inside: overwritten otherwise
            count += (lo_v <= v) & (v <= hi_v)
        if not (below <= j < below + count) or count == n:
            break  # missed (or no narrower): the quickselect below
        if over:
            above = least
        if lo_v == hi_v:  # every sample inside is the one value
            return lo_v, lo_v if j + 1 < below + count or math.isnan(above) else above
        src, j, n = inside[:count], j - below, count
    return _selected_pair(src, j, above)


@compiled
def median(x: FloatArray) -> float:
    """``np.median`` of the finite samples of ``x`` (NaN for none), as ``rows.row_median``."""
    n = int(np.count_nonzero(np.isfinite(x)))
    if n == 0:
        return math.nan
    if n % 2 == 1:
        return order_pair(x, n // 2)[0]
    lo, hi = order_pair(x, n // 2 - 1)
    return (lo + hi) / 2.0
