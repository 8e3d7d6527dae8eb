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
(a trace ordered against the stride) falls back to the quickselect: exact either way. The
quickselect too copies each partition's sides out without branching on them (Hoare's
partitions in place, faster on random samples, were slower on the maneuvers' traces).

A rank near either end (``TAIL_BELOW``: a maneuver's 0.5 and 99.5 percentiles) is found by
one pass keeping that tail's samples in order; a sample of fewer than ``SORTED_BY_INSERTION``
is sorted by insertion (numba's own sort spends some 0.5 us setting up, whatever the size).

Where a median is only compared with (a spike pass's least limit, the noise's clip),
``median_bracket`` bounds it by a strided sample and one count, which decides every sample
outside the bracket; ``median_within`` finds it exactly among the bracket's samples when one
falls inside. ``finite_count`` counts once per trace what the selections are given.

The loops index their arrays (``for i in range(x.size)``), not iterate them (``for v in x``):
numba vectorizes the first, not the second (a count over an hour's channel 21 us against 135).

Numba's on-disk cache of a kernel is not invalidated when a function it calls in another
module changes: after editing this module, delete the ``batch_kernels`` and ``batch_noise``
entries of ``__pycache__`` (``*.nbi``, ``*.nbc``) or touch those two files.
"""

from __future__ import annotations

import math

import numpy as np

from overplot.aircraft.compiled import compiled
from overplot.lti.statespace import FloatArray

INSERTION_BELOW = 16  # a quickselect's last samples: sorted
SORTED_BY_INSERTION = 64  # fewer samples: an insertion sort (numba's sort costs 0.5 us at 36)
SELECTED_BELOW = 4096  # too few to pay for the sample and the buffers: a quickselect
SAMPLES_PER_ROOT = 4  # the strided sample: this many times the square root of the samples
BRACKET_SIGMA = 3.0  # the bracket's half width, in the sample rank's standard deviations
FLOOR_BELOW = 32  # too few samples for ``median_bracket``'s sample: no bracket
FLOOR_SIGMA = 2.0  # the bracket's ranks about the sample's middle, in its standard deviations
HALF_LARGEST = 2.0**1022  # two samples below this in size add without overflow
TAIL_BELOW = 8  # a rank this near either end: one pass keeping the tail's samples in order


@compiled
def _finite(x: FloatArray, n: int) -> FloatArray:
    """The ``n`` finite samples of ``x``, in order (a copy)."""
    out = np.empty(n)
    k = 0
    for i in range(x.size):
        v = x[i]
        if math.isfinite(v):
            out[k] = v
            k += 1
    return out


@compiled
def _sort(x: FloatArray) -> None:
    """``x.sort()`` of finite samples; by insertion below ``SORTED_BY_INSERTION`` (a few
    times cheaper than numba's sort there, whose set-up is most of its time)."""
    if x.size >= SORTED_BY_INSERTION:
        x.sort()
        return
    for i in range(1, x.size):
        v = x[i]
        k = i
        while k > 0 and x[k - 1] > v:
            x[k] = x[k - 1]
            k -= 1
        x[k] = v


@compiled
def _selected_pair(x: FloatArray, j: int, above: float) -> tuple[float, float]:
    """``order_pair`` by a quickselect of the finite samples of ``x`` that copies each
    partition's two sides out without a branch on the side (a sample is written to both and
    kept by one); ``above``: the least sample above those of ``x`` (NaN: none)."""
    space = np.empty(3 * (x.size + 1))  # one allocation: the samples and the two sides
    src, left, right = space[: x.size], space[x.size + 1 : 2 * x.size + 2], space[2 * x.size + 2 :]
    n = 0
    for v in x:
        src[n] = v
        n += math.isfinite(v)  # written always, kept if finite: no branch
    while n > INSERTION_BELOW:
        a, b, c = src[0], src[n // 2], src[n - 1]
        pivot = max(min(a, b), min(max(a, b), c))  # the median of three
        below, over = 0, 0
        for i in range(n):  # no running minimum: a chain through every sample, seldom used
            v = src[i]
            left[below] = v
            below += v < pivot
            right[over] = v
            over += v > pivot
        if j < below:  # among the smaller: the pivot is the least above them
            src, left, above, n = left, src, pivot, below
        elif j < n - over:  # the pivot itself
            if j + 1 < n - over:
                return pivot, pivot
            if over:  # the least above the pivot: among its right side
                return pivot, _least_above(right[:over], pivot, pivot)
            return pivot, pivot if math.isnan(above) else above
        else:
            src, right, j, n = right, src, j - (n - over), over
    part = src[:n]
    _sort(part)
    if j + 1 < n:
        return part[j], part[j + 1]
    return part[j], part[j] if math.isnan(above) else above


@compiled
def _least_above(x: FloatArray, bound: float, own: float) -> float:
    """The least sample of ``x`` above ``bound``; ``own`` when there is none."""
    least = math.inf
    for i in range(x.size):
        v = x[i]
        if v > bound:
            least = min(least, v)
    return least if least < math.inf else own


@compiled
def _tail_pair(x: FloatArray, j: int, n: int) -> tuple[float, float]:
    """``order_pair_of`` a rank near an end (a 0.5 or 99.5 percentile of a maneuver): one
    pass keeping the ``t + 2`` samples nearest that end in order, ``t`` the rank from it;
    a sample past the kept ones (most) costs one comparison, which the processor predicts."""
    low = j <= n - 1 - j
    t = j if low else n - 1 - j
    keep = np.empty(t + 2)  # ascending from the end: the smallest, or the largest negated
    kept = 0
    for i in range(x.size):
        v = x[i]
        if not math.isfinite(v):
            continue
        v = v if low else -v
        if kept == t + 2:
            if v >= keep[t + 1]:
                continue
            kept -= 1
        k = kept
        while k > 0 and keep[k - 1] > v:
            keep[k] = keep[k - 1]
            k -= 1
        keep[k] = v
        kept += 1
    if low:
        return keep[t], keep[t + 1] if t + 1 < n else keep[t]
    return -keep[t], -keep[t - 1] if t > 0 else -keep[t]


@compiled
def finite_count(x: FloatArray) -> int:
    """How many samples of ``x`` are finite (``v - v`` is 0 for those alone: a comparison
    without a branch or a call, which the compiler vectorizes)."""
    n = 0
    for i in range(x.size):
        v = x[i]
        n += (v - v) == 0.0
    return n


@compiled
def order_pair(x: FloatArray, j: int) -> tuple[float, float]:
    """The ``j``-th and ``j + 1``-th smallest of the finite samples of ``x`` (the second
    clipped to the largest); ``x`` is left as it is. ``j`` below the number of samples."""
    return order_pair_of(x, j, finite_count(x))


@compiled
def order_pair_of(x: FloatArray, j: int, n: int) -> tuple[float, float]:
    """``order_pair`` of ``x`` with ``n`` finite samples (counted by the caller once)."""
    if min(j, n - 1 - j) < TAIL_BELOW:
        return _tail_pair(x, j, n)
    if x.size < SELECTED_BELOW:
        return _selected_pair(x, j, math.nan)
    src = x
    bound = math.nan  # the samples of ``x`` above ``src``'s are above this (NaN: none left out)
    while n >= SELECTED_BELOW:
        m = SAMPLES_PER_ROOT * int(math.sqrt(n))
        stride = max(1, src.size // m)
        strided = src[::stride]
        sample = _finite(strided, finite_count(strided))
        sample.sort()
        if sample.size < 2:
            break
        rank = (j + 0.5) * sample.size / n
        half = BRACKET_SIGMA * math.sqrt(sample.size) + 1.0
        lo_v = sample[max(0, int(rank - half))]
        hi_v = sample[min(sample.size - 1, int(rank + half))]
        inside = np.empty(src.size + 1)
        below, count = 0, 0
        for i in range(src.size):  # no branch (NaN, -inf counted nowhere): six times the speed
            v = src[i]
            below += (v < lo_v) & (v > -math.inf)
            inside[count] = v  # kept only if inside: overwritten otherwise
            count += (lo_v <= v) & (v <= hi_v)
        if not (below <= j < below + count) or count == n:
            break  # missed (or no narrower): the quickselect below
        if lo_v == hi_v:  # every sample inside is the one value
            return lo_v, lo_v if j + 1 < below + count else _least_above(x, hi_v, lo_v)
        src, j, n, bound = inside[:count], j - below, count, hi_v
    low, high = _selected_pair(src, j, math.nan)
    if j + 1 == n and not math.isnan(bound):  # the second is past the bracket (seldom):
        high = _least_above(x, bound, low)  # found then, not tracked in every pass
    return low, high


@compiled
def median(x: FloatArray) -> float:
    """``np.median`` of the finite samples of ``x`` (NaN for none), as ``rows.row_median``."""
    return median_of(x, finite_count(x))


@compiled
def median_of(x: FloatArray, n: int) -> float:
    """``median`` of ``x`` with ``n`` finite samples (counted by the caller once); on a long
    trace among ``median_bracket``'s samples (a count and a gather cheaper than the rounds of
    a full selection: an hour's channel 320 -> 235 us)."""
    if n >= SELECTED_BELOW:
        floor, ceiling = median_bracket(x, n)
        if math.isfinite(floor) and math.isfinite(ceiling):
            return _within(x, n, floor, ceiling)
    if n == 0:
        return math.nan
    if n % 2 == 1:
        return order_pair_of(x, n // 2, n)[0]
    lo, hi = order_pair_of(x, n // 2 - 1, n)
    return (lo + hi) / 2.0


@compiled
def median_bracket(x: FloatArray, n: int) -> tuple[float, float]:
    """Two values about ``median(x)`` (``x`` with ``n`` finite samples), the one no greater,
    the other no less, near it: the strided sample's order statistics ``FLOOR_SIGMA`` below
    and above its middle, each kept if no more than half the samples lie beyond it (one
    count, no selection: a few times cheaper); -inf, inf where one misses or there are too
    few samples. Where a median is only judged against (a spike pass's least limit, the
    noise's clip), a bracket decides every sample outside it without the median itself."""
    if n < FLOOR_BELOW:
        return -math.inf, math.inf
    stride = max(1, x.size // (2 * int(math.sqrt(n))))
    strided = x[::stride]
    sample = _finite(strided, finite_count(strided))
    _sort(sample)
    half = FLOOR_SIGMA * math.sqrt(sample.size) / 2.0
    lo_rank, hi_rank = int(sample.size / 2.0 - half), int(sample.size / 2.0 + half)
    if lo_rank < 0 or hi_rank >= sample.size:
        return -math.inf, math.inf
    floor, ceiling = sample[lo_rank], sample[hi_rank]
    below, above = 0, 0
    for i in range(x.size):  # an infinite sample counts too: a looser bound only
        v = x[i]
        below += v < floor
        above += v > ceiling
    # the lower middle sample (the median if n is odd) is at least the floor when no more
    # than (n - 1) // 2 lie below; the upper at most the ceiling when no more than
    # n - 1 - n // 2 lie above; and their mean between them, where their sum cannot overflow
    floor = floor if below <= (n - 1) // 2 and floor > -HALF_LARGEST else -math.inf
    ceiling = ceiling if above <= n - 1 - n // 2 and ceiling < HALF_LARGEST else math.inf
    return floor, ceiling


@compiled
def median_within(x: FloatArray, n: int, floor: float, ceiling: float) -> float:
    """``median_of(x, n)`` given ``median_bracket``'s bounds of it: the rank among the samples
    between them (one pass counts those below and gathers those inside), not among all."""
    if not (math.isfinite(floor) and math.isfinite(ceiling)):
        return median_of(x, n)
    return _within(x, n, floor, ceiling)


@compiled
def _within(x: FloatArray, n: int, floor: float, ceiling: float) -> float:
    """``median_within`` of finite bounds."""
    inside = np.empty(x.size + 1)
    below, count = 0, 0
    for i in range(x.size):  # no branch on the side (NaN, -inf counted nowhere)
        v = x[i]
        below += (v < floor) & (v > -math.inf)
        inside[count] = v  # kept only if inside: overwritten otherwise
        count += (floor <= v) & (v <= ceiling)
    # both middle samples are inside the bracket: their ranks there
    j = (n - 1) // 2 - below
    low, high = order_pair_of(inside[:count], j, count)
    return low if n % 2 == 1 else (low + high) / 2.0
