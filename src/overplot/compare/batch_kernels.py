"""The agreement figures of many spans in one compiled pass (the batch path's metrics).

``metrics.agreement_rows`` (numpy, the live path's and the reference) pads every span to
the longest and makes a dozen temporaries of the whole padded array per step; over an hour's
maneuvers and the hour itself that is some 3 M samples through sorts and FFTs. Here each span
is read in place from the flight's arrays (first tick, end tick, which channel, which
prediction) and reduced in a few loops over scratch buffers allocated once a call: the spikes
and the residual's noise (``compare.batch_noise``: the live rules' kernels), Theil's
U, the rms, the longest run outside the band and the lag (the same correlation scores, summed
directly over the +-0.5 s lags instead of by FFT, the lags inner). Medians are order
statistics by selection (``compare.batch_order``), not sorts: the same values. The summation
order differs from numpy's pairwise sums: the figures agree to rounding
(tests/compare/test_batch_kernels.py holds them to 1e-9 against ``agreement_rows``; ``1 - rho``
near 0, which a Theil proportion magnifies, is found without cancellation, ``_apart``).

Two passes, because the band is ``noise.widened`` of the noise (Python's ``math.hypot``, to
the last bit the live rule): ``span_noise`` cleans the spikes and measures the noise and the
peak, the caller widens the bands, ``span_figures`` judges against them.
"""

from __future__ import annotations

import math

import numpy as np

from overplot.aircraft.compiled import compiled
from overplot.compare.batch_noise import IntArray, find_spikes_into, noise_into
from overplot.lti.statespace import FloatArray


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
def any_finite(x: FloatArray, first: IntArray, end: IntArray, out: np.ndarray) -> None:
    """``out[row, r]``: any finite sample in ``x[row, first[r]:end[r]]`` (stops at the first)."""
    for row in range(x.shape[0]):
        for r in range(first.size):
            for k in range(first[r], end[r]):
                if math.isfinite(x[row, k]):
                    out[row, r] = True
                    break


@compiled
def _longest(first: IntArray, end: IntArray) -> int:
    """The longest span's ticks (a call's scratch size)."""
    most = 0
    for r in range(first.size):
        most = max(most, end[r] - first[r])
    return most


@compiled
def span_noise(
    measured: FloatArray, predicted: FloatArray, channel: IntArray, source: IntArray,
    first: IntArray, end: IntArray, cleaned: FloatArray, out: FloatArray,
) -> None:  # fmt: skip
    """Per span ``r``: the flight ``measured[channel[r], first[r]:end[r]]`` with its spikes
    made NaN, into ``cleaned[channel[r], ...]`` (spans of one channel do not overlap); and
    ``out[r]`` = (spikes, kept samples, residual noise, peak |measured| kept, diverged)."""
    most = _longest(first, end)
    y, res, w = np.empty(most), np.empty(most), np.empty(most)
    found, spiked = np.empty(most, np.int64), np.empty(most, np.bool_)
    for r in range(channel.size):
        a, b = first[r], end[r]
        n = b - a
        m = measured[channel[r], a:b]
        p = predicted[source[r], a:b]
        row = cleaned[channel[r], a:b]
        out[r, 0] = find_spikes_into(m, y, res, w, found, spiked)
        kept, diverged, peak = 0, 0, 0.0
        for k in range(n):
            v = math.nan if spiked[k] else m[k]
            row[k] = v
            if math.isfinite(v) and math.isfinite(p[k]):
                res[k] = v - p[k]
                kept += 1
                peak = max(peak, abs(v))
            else:
                res[k] = math.nan
                diverged += math.isfinite(v)
        out[r, 1] = kept
        out[r, 2] = noise_into(res[:n], y, w)
        out[r, 3] = peak
        out[r, 4] = diverged


@compiled
def _lag_dots(m: FloatArray, p: FloatArray, top: int, dots: FloatArray) -> None:
    """``dots[top + k]`` = the sum of ``m[i + k] p[i]`` over the overlap, ``k`` in
    ``-top..top``: the prediction's samples outer and the lags inner, where every lag's
    product is inside the arrays, so that the lags' sums are independent lanes the processor
    adds side by side (41 dot products a span at the cost of a dozen)."""
    n = m.size
    width = 2 * top + 1
    d = dots[:width]
    d[:] = 0.0
    lo = min(top, n)
    hi = max(lo, n - top)
    i = lo
    while i + 3 < hi:  # four samples a step: a quarter of the loads and stores of the sums
        pi, pj, pk, pl = p[i], p[i + 1], p[i + 2], p[i + 3]
        seg = m[i - top : i + top + 4]  # a slice: indices the compiler sees in bounds
        for k in range(width):
            d[k] += (seg[k] * pi + seg[k + 1] * pj) + (seg[k + 2] * pk + seg[k + 3] * pl)
        i += 4
    while i < hi:
        seg = m[i - top : i + top + 1]
        for k in range(width):
            d[k] += seg[k] * p[i]
        i += 1
    for i in range(n):  # the edges: some lags fall outside
        if lo <= i < hi:
            continue
        for k in range(width):
            j = i + k - top
            if 0 <= j < n:
                dots[k] += m[j] * p[i]


@compiled
def _best_lag(
    m: FloatArray, p: FloatArray, m2: FloatArray, p2: FloatArray, top: int, dt_s: float,
    dots: FloatArray,
) -> float:  # fmt: skip
    """``metrics._lag_rows`` of one centred scaled pair, with ``m2``, ``p2`` the running sums
    of their squares (``[0] = 0``): the best correlation's lag (the first of equal ones)."""
    n = m.size
    _lag_dots(m, p, top, dots)
    best, best_lag = -np.inf, -top
    for lag in range(-top, top + 1):
        a = abs(lag)
        if a > min(top, n - 1):
            continue
        ka, kb = max(n - a, 0), min(a, n)
        if lag >= 0:
            norm = math.sqrt(m2[n] - m2[kb]) * math.sqrt(p2[ka])
        else:
            norm = math.sqrt(m2[ka]) * math.sqrt(p2[n] - p2[kb])
        score = dots[lag + top] / norm if norm > 0 else -np.inf
        if score > best:
            best, best_lag = score, lag
    return best_lag * dt_s


@compiled
def _apart(dm: FloatArray, dp: FloatArray, vm: float, vp: float, cv: float) -> float:
    """``1 - rho`` of centred ``dm``, ``dp`` (sums of squares ``vm``, ``vp``, of products
    ``cv``), clipped to [0, 2]: near 1, as half the sum of squares of the normalized traces'
    difference, which has no cancellation (``1 - cv / sqrt(vm vp)`` is the sums' rounding
    magnified, some 1e-12 of a covariance proportion of a prediction the flight scaled)."""
    q = math.sqrt(vm * vp)
    if cv <= 0.0 or q == 0.0:
        return 1.0 - min(max(cv / q, -1.0), 1.0) if q > 0 else 1.0 - math.copysign(1.0, cv)
    am, ap = 1.0 / math.sqrt(vm), 1.0 / math.sqrt(vp)
    total = 0.0
    for i in range(dm.size):
        d = dm[i] * am - dp[i] * ap
        total += d * d
    return min(total / 2.0, 2.0)


@compiled
def span_figures(
    cleaned: FloatArray, predicted: FloatArray, channel: IntArray, source: IntArray,
    first: IntArray, end: IntArray, band: FloatArray, top: int, dt_s: float, out: FloatArray,
) -> None:  # fmt: skip
    """Per span with kept samples: ``out[r]`` = (U, its three proportions, rms, max |error|,
    longest run outside ``band[r]`` in ticks, lag s). Three passes a span: the kept samples
    gathered (with the run, the peak, max |error|), scaled (the plain sums), centred (the
    centred sums: Theil's proportions in the two-pass form that keeps ``1 - rho`` exact)."""
    most = _longest(first, end)
    mb, pb = np.empty(most), np.empty(most)
    m2, p2 = np.zeros(most + 1), np.zeros(most + 1)
    dots = np.empty(2 * top + 1)
    for r in range(channel.size):
        a, b = first[r], end[r]
        y = cleaned[channel[r], a:b]
        p = predicted[source[r], a:b]
        run, longest, n, peak, worst = 0, 0, 0, 0.0, -np.inf
        for i in range(b - a):
            if not math.isfinite(y[i]):
                continue
            outside = True
            if math.isfinite(p[i]):
                error = abs(y[i] - p[i])
                mb[n], pb[n] = y[i], p[i]
                n += 1
                peak = max(peak, abs(y[i]), abs(p[i]))
                worst = max(worst, error)
                outside = error > band[r]
            run = run + 1 if outside else 0
            longest = max(longest, run)
        # numpy's rows are scaled by the peak (no square overflows); a power of two next to
        # it does the same with exact products, not divisions (the figures do not depend on it)
        exponent = min(max(math.frexp(peak if peak > 0.0 else 1.0)[1], -1000), 1023)
        scale, inv = math.ldexp(1.0, exponent), math.ldexp(1.0, -exponent)
        k = float(max(n, 1))
        sm = sp = smm = spp = see = sqe = 0.0
        m_at, p_at = (mb[0] * inv, pb[0] * inv) if n else (0.0, 0.0)
        for i in range(n):
            e = abs(mb[i] - pb[i]) * inv  # unscaled first, as the rms of numpy's rows
            mi, pi = mb[i] * inv, pb[i] * inv
            mb[i], pb[i] = mi, pi
            sm += mi - m_at  # about the first sample: a constant's mean exact, centred 0
            sp += pi - p_at
            smm += mi * mi
            spp += pi * pi
            see += (mi - pi) * (mi - pi)
            sqe += e * e
        mm, mp = m_at + sm / k, p_at + sp / k
        vm = vp = cv = 0.0
        moved_m = moved_p = False
        for i in range(n):
            dm, dp = mb[i] - mm, pb[i] - mp
            mb[i], pb[i] = dm, dp
            vm += dm * dm
            vp += dp * dp
            cv += dm * dp
            m2[i + 1], p2[i + 1] = vm, vp
            moved_m |= dm != 0.0
            moved_p |= dp != 0.0
        mse = see / k
        if mse == 0.0:
            out[r, :4] = 0.0
        else:
            sd_m, sd_p = math.sqrt(vm / k), math.sqrt(vp / k)
            apart = 1.0  # 1 - rho
            if sd_m > 0 and sd_p > 0:
                apart = _apart(mb[:n], pb[:n], vm, vp, cv)
            out[r, 0] = math.sqrt(mse) / (math.sqrt(smm / k) + math.sqrt(spp / k))
            out[r, 1] = (mm - mp) ** 2 / mse
            out[r, 2] = (sd_m - sd_p) ** 2 / mse
            out[r, 3] = 2.0 * apart * sd_m * sd_p / mse
        out[r, 4] = scale * math.sqrt(sqe / k)
        out[r, 5] = worst
        out[r, 6] = longest
        lag = 0.0
        if moved_m and moved_p:
            lag = _best_lag(mb[:n], pb[:n], m2, p2, top, dt_s, dots)
        out[r, 7] = lag
