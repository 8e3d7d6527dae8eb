"""The spikes' and the noise's kernels of the batch path (``compare.batch_kernels``' first
pass, ``span_noise``): ``telemetry.spikes.find_spikes`` and ``noise.noise_rms`` of a span,
read in place, into scratch buffers a call allocates once; the same samples, the same bits.

The medians are order statistics by selection (``compare.batch_order``), each trace's finite
samples counted once. A spike pass's candidates are sought above a floor of its least limit
(``median_bracket``: a count, no selection); the limit's exact median is found only for a
pass that has some (a third of the maneuvers). The residual and the second differences are
loops over shifted slices, which the compiler vectorizes.
"""

from __future__ import annotations

import math

import numpy as np

from overplot.aircraft.compiled import compiled
from overplot.compare.batch_order import (
    median_bracket,
    median_of,
    median_within,
    order_pair_of,
)
from overplot.compare.noise import CLIP_SIGMA, MIN_SAMPLES, SECOND_DIFFERENCE_GAIN
from overplot.lti.statespace import FloatArray
from overplot.telemetry.spikes import (
    FLOOR_FRACTION,
    MAD_TO_SIGMA,
    MAX_PASSES,
    RETURN_RATIO,
    THRESHOLD_SIGMA,
)

IntArray = np.ndarray  # int64 index arrays (numba takes no generic aliases)


@compiled
def _percentile(x: FloatArray, n: int, q: float) -> float:
    """``rows.row_percentile`` (numpy's linear method) of the ``n`` finite samples of ``x``."""
    virtual = (n - 1) * (q / 100.0)
    lo = math.floor(virtual)
    t = virtual - lo
    a, b = order_pair_of(x, int(lo), n)
    diff = b - a
    return float(b - diff * (1.0 - t) if t >= 0.5 else a + diff * t)


@compiled
def _residual_into(y: FloatArray, r: FloatArray) -> int:
    """``spikes.leave_one_out_residual`` of ``y`` into ``r[:y.size]``; how many are finite
    (``finite_count``'s test, in the same pass)."""
    n = y.size
    for k in range(min(2, n)):
        r[k] = math.nan
    for k in range(max(2, n - 2), n):
        r[k] = math.nan
    # shifted slices: a loop the compiler vectorizes (a quarter of the time), the same bits
    a, b, c, d, e, out = y[: n - 4], y[1 : n - 3], y[2 : n - 2], y[3 : n - 1], y[4:], r[2 : n - 2]
    finite = 0
    for k in range(n - 4):
        v = c[k] - (-a[k] + 4.0 * b[k] + 4.0 * d[k] - e[k]) / 6.0
        out[k] = v
        finite += (v - v) == 0.0
    return finite


@compiled
def _size(v: float) -> float:
    """A residual's size as the candidates are judged: 0 where it is not finite."""
    return abs(v) if math.isfinite(v) else 0.0


@compiled
def _deviations_into(r: FloatArray, centre: float, w: FloatArray) -> int:
    """``w = |r - centre|`` (NaN stays NaN); how many are finite (one may overflow to inf,
    which the median leaves out as the live rule's does)."""
    judged = 0
    for k in range(r.size):
        v = abs(r[k] - centre)
        w[k] = v
        judged += (v - v) == 0.0
    return judged


@compiled
def find_spikes_into(
    trace: FloatArray, y: FloatArray, r: FloatArray, w: FloatArray, found: IntArray,
    spikes: np.ndarray,
) -> int:  # fmt: skip
    """``spikes.find_spikes`` of ``trace`` (the module's defaults) into ``spikes[:n]``; the
    number found. ``y``, ``r``, ``w``, ``found``: scratch of at least ``n`` samples (one set
    for every span of a call: no trace copied or allocated per span and pass)."""
    n = trace.size
    y, r, w, spikes = y[:n], r[:n], w[:n], spikes[:n]
    finite = 0
    for k in range(n):
        y[k] = trace[k]
        spikes[k] = False
        finite += math.isfinite(trace[k])
    if finite < 8:
        return 0
    spread = math.nan  # measured only when a candidate needs it (most spans have none)
    for _ in range(MAX_PASSES):
        judged = _residual_into(y, r)
        if judged == 0:  # nothing judged
            break
        centre = median_of(r, judged)
        judged = _deviations_into(r, centre, w)
        # the limit is at least ``least``, at least ``floor`` (below it): the candidates are
        # sought above the floor, the exact median found only for a pass that has some
        low, high = median_bracket(w, judged)
        floor = THRESHOLD_SIGMA * (MAD_TO_SIGMA * low)
        count = 0  # the sizes found where they are judged: ``w`` keeps the deviations
        for k in range(2, n - 2):
            s = _size(r[k])
            if not s > floor:
                continue
            if s < max(_size(r[k - 2]), _size(r[k - 1]), _size(r[k + 1]), _size(r[k + 2])):
                continue
            c = y[k]
            outward = max(abs(y[k - 1] - y[k - 2]), abs(y[k + 2] - y[k + 1]))
            sign = 1.0 if r[k] > 0 else -1.0 if r[k] < 0 else 0.0
            jump = min(sign * (c - y[k - 1]), sign * (c - y[k + 1]))
            if jump > RETURN_RATIO * outward:
                found[count] = k
                count += 1
        if count == 0:
            break
        if math.isnan(spread):  # the trace as it came in: its percentiles
            spread = _percentile(trace, finite, 99.5) - _percentile(trace, finite, 0.5)
        least = THRESHOLD_SIGMA * (MAD_TO_SIGMA * median_within(w, judged, low, high))
        limit = max(least, FLOOR_FRACTION * spread)
        kept = 0
        for i in range(count):  # above the limit: the same as the one test with it
            if abs(r[found[i]]) > limit:  # a candidate's residual is finite
                found[kept] = found[i]
                kept += 1
        if kept == 0:
            break
        for i in range(kept):  # after the pass: each judged on the trace as it came in
            spikes[found[i]] = True
            y[found[i]] -= r[found[i]]  # replaced by the prediction from the neighbours
    return int(np.count_nonzero(spikes))


@compiled
def spikes_of(trace: FloatArray) -> np.ndarray:
    """``spikes.find_spikes`` of one trace with the module's defaults."""
    n = trace.size
    spikes = np.zeros(n, dtype=np.bool_)
    find_spikes_into(trace, np.empty(n), np.empty(n), np.empty(n), np.empty(n, np.int64), spikes)
    return spikes


@compiled
def noise_into(x: FloatArray, d2: FloatArray, off: FloatArray) -> float:
    """``noise.noise_rms`` of ``x``; ``d2``, ``off``: scratch of at least ``x.size``."""
    if x.size < 3:
        return math.nan
    m = x.size - 2
    d2, off = d2[:m], off[:m]
    a, b, c = x[:m], x[1 : m + 1], x[2:]  # slices: a loop the compiler vectorizes
    finite = 0
    for k in range(m):
        d = c[k] - 2.0 * b[k] + a[k]
        d2[k] = d
        finite += (d - d) == 0.0  # finite_count's test
    if finite < MIN_SAMPLES - 2:
        return math.nan
    centre = median_of(d2, finite)
    deviating = 0  # a deviation may overflow to inf, which the median leaves out
    for k in range(m):
        v = abs(d2[k] - centre)
        off[k] = v
        deviating += (v - v) == 0.0
    # the clip decided by a bracket of the MAD where no deviation falls inside it (most
    # spans: the clip is far in the tail), by the MAD itself where one does
    low, high = median_bracket(off, deviating)
    if low > 0.0:
        clip_lo, clip_hi = CLIP_SIGMA * (MAD_TO_SIGMA * low), CLIP_SIGMA * (MAD_TO_SIGMA * high)
        total, count, unsure = 0.0, 0, 0
        for k in range(m):
            v = off[k]  # NaN where d2 is: neither below nor above
            inside = v <= clip_lo
            total += d2[k] * d2[k] if inside else 0.0
            count += inside
            unsure += (v > clip_lo) & (v <= clip_hi)
        if unsure == 0:
            return (math.sqrt(total / count) if count else math.nan) / SECOND_DIFFERENCE_GAIN
    scale = MAD_TO_SIGMA * median_within(off, deviating, low, high)
    total, count = 0.0, 0
    for k in range(m):
        if not math.isfinite(d2[k]):
            continue
        if (off[k] <= CLIP_SIGMA * scale) if scale > 0 else (d2[k] == centre):
            total += d2[k] * d2[k]
            count += 1
    rms = math.sqrt(total / count) if count else math.nan
    return rms / SECOND_DIFFERENCE_GAIN


@compiled
def noise_of(x: FloatArray) -> float:
    """``noise.noise_rms`` of one trace."""
    return noise_into(x, np.empty(x.size), np.empty(x.size))
