"""The agreement figures of many spans in one compiled pass (the batch path's metrics).

``metrics.agreement_rows`` (numpy, the live path's and the reference) pads every span to
the longest and makes a dozen temporaries of the whole padded array per step; over an hour's
maneuvers and the hour itself that is some 3 M samples through sorts and FFTs. Here each span
is read in place from the flight's arrays (first tick, end tick, which channel, which
prediction) and reduced in one loop: the spikes (``telemetry.spikes``' rule, pass by pass),
the residual's noise (``compare.noise``), Theil's U, the rms, the longest run outside the band
and the lag (the same correlation scores, summed directly over the +-0.5 s lags instead of by
FFT). Medians are order statistics by selection (``compare.batch_order``), not sorts: the
same values. The summation order differs from numpy's pairwise sums: the figures agree to
rounding (tests/compare/test_batch_kernels.py holds them to 1e-9 against ``agreement_rows``: a Theil
proportion of ``1 - rho`` near 0 magnifies the last bits).

Two passes, because the band is ``noise.widened`` of the noise (Python's ``math.hypot``, to
the last bit the live rule): ``span_noise`` cleans the spikes and measures the noise and the
peak, the caller widens the bands, ``span_figures`` judges against them.
"""

from __future__ import annotations

import math

import numpy as np

from overplot.aircraft.compiled import compiled
from overplot.compare.batch_order import median, order_pair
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
    a, b = order_pair(x, int(lo))
    diff = b - a
    return float(b - diff * (1.0 - t) if t >= 0.5 else a + diff * t)


@compiled
def restarted_peak(magnitude: FloatArray, restarts: IntArray) -> FloatArray:
    """The running maximum of ``magnitude``, from 0 again at each tick of ``restarts``
    (sorted): a band's peak over a flight's maneuvers (``ToleranceBand.reset``)."""
    out = np.empty(magnitude.size)
    peak, r = 0.0, 0
    for k in range(magnitude.size):
        while r < restarts.size and restarts[r] <= k:
            if restarts[r] == k:
                peak = 0.0
            r += 1
        peak = max(peak, magnitude[k])
        out[k] = peak
    return out


@compiled
def _residual(y: FloatArray) -> FloatArray:
    """``spikes.leave_one_out_residual`` of one trace."""
    r = np.full(y.size, np.nan)
    for k in range(2, y.size - 2):
        r[k] = y[k] - (-y[k - 2] + 4.0 * y[k - 1] + 4.0 * y[k + 1] - y[k + 2]) / 6.0
    return r


@compiled
def spikes_of(trace: FloatArray) -> np.ndarray:
    """``spikes.find_spikes`` of one trace with the module's defaults."""
    y = trace.copy()
    n = y.size
    spikes = np.zeros(n, dtype=np.bool_)
    finite = int(np.count_nonzero(np.isfinite(y)))
    if finite < 8:
        return spikes
    spread = _percentile(y, finite, 99.5) - _percentile(y, finite, 0.5)
    for _ in range(MAX_PASSES):
        r = _residual(y)
        centre = median(r)
        if math.isnan(centre):  # nothing judged
            break
        scale = MAD_TO_SIGMA * median(np.abs(r - centre))
        limit = max(THRESHOLD_SIGMA * scale, FLOOR_FRACTION * spread)
        size = np.where(np.isfinite(r), np.abs(r), 0.0)
        found = np.zeros(n, dtype=np.bool_)
        any_found = False
        for k in range(2, n - 2):
            s = size[k]
            if not s > limit:
                continue
            if s < max(size[k - 2], size[k - 1], size[k + 1], size[k + 2]):
                continue
            c = y[k]
            outward = max(abs(y[k - 1] - y[k - 2]), abs(y[k + 2] - y[k + 1]))
            sign = 1.0 if r[k] > 0 else -1.0 if r[k] < 0 else 0.0
            jump = min(sign * (c - y[k - 1]), sign * (c - y[k + 1]))
            if jump > RETURN_RATIO * outward:
                found[k] = True
                any_found = True
        if not any_found:
            break
        for k in range(n):
            if found[k]:
                spikes[k] = True
                y[k] -= r[k]  # replaced by the prediction from the neighbours
    return spikes


@compiled
def noise_of(x: FloatArray) -> float:
    """``noise.noise_rms`` of one trace."""
    if x.size < 3:
        return math.nan
    d2 = x[2:] - 2.0 * x[1:-1] + x[:-2]
    finite = np.isfinite(d2)
    centre = median(d2)
    off = np.abs(d2 - centre)
    scale = MAD_TO_SIGMA * median(off)
    total, count = 0.0, 0
    for k in range(d2.size):
        if not finite[k]:
            continue
        if (off[k] <= CLIP_SIGMA * scale) if scale > 0 else (d2[k] == centre):
            total += d2[k] * d2[k]
            count += 1
    if np.count_nonzero(finite) < MIN_SAMPLES - 2:
        return math.nan
    rms = math.sqrt(total / count) if count else math.nan
    return rms / SECOND_DIFFERENCE_GAIN


@compiled
def span_noise(
    measured: FloatArray, predicted: FloatArray, channel: IntArray, source: IntArray,
    first: IntArray, end: IntArray, cleaned: FloatArray, out: FloatArray,
) -> None:  # fmt: skip
    """Per span ``r``: the flight ``measured[channel[r], first[r]:end[r]]`` with its spikes
    made NaN, into ``cleaned[channel[r], ...]`` (spans of one channel do not overlap); and
    ``out[r]`` = (spikes, kept samples, residual noise, peak |measured| kept, diverged)."""
    for r in range(channel.size):
        a, b = first[r], end[r]
        m = measured[channel[r], a:b]
        p = predicted[source[r], a:b]
        spiked = spikes_of(m)
        y = np.where(spiked, np.nan, m)
        cleaned[channel[r], a:b] = y
        keep = np.isfinite(y) & np.isfinite(p)
        residual = np.where(keep, y - p, np.nan)
        peak = 0.0
        for k in range(y.size):
            if keep[k]:
                peak = max(peak, abs(y[k]))
        diverged = np.isfinite(y) & ~np.isfinite(p)
        out[r, 0] = np.count_nonzero(spiked)
        out[r, 1] = np.count_nonzero(keep)
        out[r, 2] = noise_of(residual)
        out[r, 3] = peak
        out[r, 4] = np.count_nonzero(diverged)


@compiled
def _theil(m: FloatArray, p: FloatArray, out: FloatArray) -> None:
    """``metrics._theil_rows`` of one scaled pair, into ``out[:4]``."""
    k = float(max(m.size, 1))
    mse = np.sum((m - p) ** 2) / k
    if mse == 0.0:
        out[:4] = 0.0
        return
    den = math.sqrt(np.sum(m**2) / k) + math.sqrt(np.sum(p**2) / k)
    mm, mp = np.sum(m) / k, np.sum(p) / k
    dm, dp = m - mm, p - mp
    vm, vp = np.sum(dm**2), np.sum(dp**2)
    sm, sp = math.sqrt(vm / k), math.sqrt(vp / k)
    rho = 0.0
    if sm > 0 and sp > 0:
        rho = min(max(np.sum(dm * dp) / math.sqrt(vm * vp), -1.0), 1.0)
    out[0] = math.sqrt(mse) / den
    out[1] = (mm - mp) ** 2 / mse
    out[2] = (sm - sp) ** 2 / mse
    out[3] = 2.0 * (1.0 - rho) * sm * sp / mse


@compiled
def _dot(x: FloatArray, y: FloatArray) -> float:
    """``x . y`` in four interleaved partial sums (independent chains the processor
    overlaps: a strict sum in one chain waits on each addition)."""
    a = b = c = d = 0.0
    n4 = x.size - x.size % 4
    for i in range(0, n4, 4):
        a += x[i] * y[i]
        b += x[i + 1] * y[i + 1]
        c += x[i + 2] * y[i + 2]
        d += x[i + 3] * y[i + 3]
    for i in range(n4, x.size):
        a += x[i] * y[i]
    return (a + b) + (c + d)


@compiled
def _lag(m: FloatArray, p: FloatArray, top: int, dt_s: float) -> float:
    """``metrics._lag_rows`` of one scaled pair: the correlation scores summed directly."""
    n = m.size
    k = float(max(n, 1))
    m = m - np.sum(m) / k
    p = p - np.sum(p) / k
    if not np.any(m != 0) or not np.any(p != 0):
        return 0.0
    m2 = np.zeros(n + 1)
    p2 = np.zeros(n + 1)
    for i in range(n):
        m2[i + 1] = m2[i] + m[i] * m[i]
        p2[i + 1] = p2[i] + p[i] * p[i]
    best, best_lag = -np.inf, -top
    for lag in range(-top, top + 1):
        a = abs(lag)
        if a > min(top, n - 1):
            continue
        ka, kb = max(n - a, 0), min(a, n)
        # flight sample i + lag against prediction sample i
        dots = _dot(m[a:], p[: n - a]) if lag >= 0 else _dot(m[: n - a], p[a:])
        if lag >= 0:
            norm = math.sqrt(m2[n] - m2[kb]) * math.sqrt(p2[ka])
        else:
            norm = math.sqrt(m2[ka]) * math.sqrt(p2[n] - p2[kb])
        if norm > 0 and dots / norm > best:
            best, best_lag = dots / norm, lag
    return best_lag * dt_s


@compiled
def span_figures(
    cleaned: FloatArray, predicted: FloatArray, channel: IntArray, source: IntArray,
    first: IntArray, end: IntArray, band: FloatArray, top: int, dt_s: float, out: FloatArray,
) -> None:  # fmt: skip
    """Per span with kept samples: ``out[r]`` = (U, its three proportions, rms, max |error|,
    longest run outside ``band[r]`` in ticks, lag s)."""
    for r in range(channel.size):
        a, b = first[r], end[r]
        y = cleaned[channel[r], a:b]
        p = predicted[source[r], a:b]
        flown = np.isfinite(y)
        keep = flown & np.isfinite(p)
        mk, pk = y[keep], p[keep]
        error = np.abs(mk - pk)
        peak = max(np.max(np.abs(mk)), np.max(np.abs(pk))) if mk.size else 0.0
        scale = peak if peak > 0.0 else 1.0
        m0, p0 = mk / scale, pk / scale
        _theil(m0, p0, out[r])
        out[r, 4] = scale * math.sqrt(np.sum((error / scale) ** 2) / max(mk.size, 1))
        out[r, 5] = np.max(error)
        run, longest = 0, 0
        for i in range(y.size):
            if not flown[i]:
                continue
            if not keep[i] or abs(y[i] - p[i]) > band[r]:
                run += 1
                longest = max(longest, run)
            else:
                run = 0
        out[r, 6] = longest
        out[r, 7] = _lag(m0, p0, top, dt_s)
