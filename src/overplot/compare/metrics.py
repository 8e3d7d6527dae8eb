"""Agreement between a measured and a predicted time history of one channel.

References
----------
- H. Theil, *Economic Forecasts and Policy*, 1961: the inequality coefficient and its bias,
  variance and covariance proportions.
- 14 CFR Part 60, Appendix A, Table A2A: a tolerance in percent applies to the parameter's
  maximum in the maneuver; where two are given, the less restrictive may be used.
- E. A. Morelli, SIDPAC ``estlag``: a pure time shift by cross-correlation.

The verdict (``agrees``, ``disagrees``, ``not excited``) is judged against the measured
noise (``compare.noise``): isolated spikes of the flight trace are excluded first
(``telemetry.spikes``, the rule identification uses), the band is widened by the noise, and
a channel whose flight did not move beyond the noise (``compare.noise.EXCITED_SIGMA``) is
``not excited``: its U (of noise against a prediction of next to nothing) and tolerance check
say nothing and are left out, unless the prediction left the band all the same (a model that
departs from a quiet flight is wrong: ``disagrees``). A prediction that drifts inside the band
(a lateral model integrating the surfaces' noise in a pitch maneuver) excites nothing.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from overplot.compare.detectors import DIVERGENCE_HOLD_S
from overplot.compare.noise import EXCITED_SIGMA, noise_rms_rows, widened
from overplot.lti.card import Tolerance
from overplot.lti.statespace import FloatArray
from overplot.telemetry.rows import compact, longest_runs
from overplot.telemetry.spikes import spike_rows

AGREES, DISAGREES, NOT_EXCITED = "agrees", "disagrees", "not excited"
LAG_WINDOW_S = 0.5  # the lags searched, each way (``best_lag_s``)


@dataclass(frozen=True)
class Agreement:
    """How well a prediction follows the flight on one channel over one span of frames."""

    tic: float  # Theil's inequality coefficient U: 0 perfect, 1 no agreement; NaN unexcited
    bias_proportion: float
    variance_proportion: float
    covariance_proportion: float
    rms: float  # rms of measured - predicted, the channel's unit
    max_abs: float  # largest |measured - predicted|
    tolerance: float  # the band applied: max(abs, rel * max |measured|) widened by the noise
    longest_outside_s: float  # the longest time the residual stayed outside the band
    # never outside the band longer than the divergence hold time; None when not excited
    within_tolerance: bool | None
    lag_s: float  # best shift of the prediction onto the flight; > 0: the flight lags
    frames: int
    noise_rms: float = math.nan  # the residual's noise (compare.noise), the channel's unit
    excited: bool = True  # the flight left trim by more than the noise
    verdict: str = AGREES  # agrees | disagrees | not excited
    spikes_excluded: int = 0  # flight samples left out as isolated spikes

    def to_dict(self) -> dict[str, float | bool | int | str | None]:
        return asdict(self)


def theil(measured: FloatArray, predicted: FloatArray) -> tuple[float, float, float, float]:
    """Theil's U and its bias, variance and covariance proportions (which sum to 1).

    ``U = rms(m - s) / (rms(m) + rms(s))``; with the mean-square error ``MSE``,
    ``U_M = (mean m - mean s)^2 / MSE``, ``U_S = (std m - std s)^2 / MSE``,
    ``U_C = 2 (1 - r) std m std s / MSE`` (population standard deviations).
    """
    m, p, n = _one_row(measured, predicted)
    u, bias, variance, covariance = (float(v) for v in _theil_rows(m, p, n)[0])
    return u, bias, variance, covariance


def _one_row(measured: FloatArray, predicted: FloatArray) -> tuple[FloatArray, FloatArray, Any]:
    """Two finite signals as one row each, scaled to at most 1 (``_theil_rows``'s input)."""
    scale = _scale(measured, predicted)
    m = np.asarray(measured, dtype=np.float64).reshape(1, -1) / scale
    p = np.asarray(predicted, dtype=np.float64).reshape(1, -1) / scale
    return m, p, np.array([m.shape[1]])


def _scale(*signals: FloatArray) -> float:
    """The largest magnitude among finite signals (1 for signals of zeros)."""
    peak = max(float(np.max(np.abs(x))) if x.size else 0.0 for x in signals)
    return peak if peak > 0.0 else 1.0


def best_lag_s(
    measured: FloatArray, predicted: FloatArray, dt_s: float, *, max_lag_s: float = LAG_WINDOW_S
) -> float:
    """The shift (s) of the prediction that best matches the flight, by cross-correlation of
    the mean-removed signals; positive when the flight lags the prediction."""
    m, p, n = _one_row(measured, predicted)  # the lag does not depend on the scale
    return float(_lag_rows(m, p, n, dt_s, max_lag_s)[0])


def tolerance_band(tolerance: Tolerance | None, measured: FloatArray) -> float:
    """The band the residual must stay in: the less restrictive of ``abs`` and ``rel`` times
    the largest measured magnitude; infinite when the channel has no tolerance."""
    if tolerance is None:
        return math.inf
    peak = float(np.max(np.abs(measured))) if measured.size else 0.0
    return max(tolerance.abs, tolerance.rel * peak)


def longest_run(flags: NDArray[np.bool_]) -> int:
    """The length of the longest run of True."""
    return int(longest_runs(np.asarray(flags, dtype=bool).reshape(1, -1))[0])


def agreement(
    measured: FloatArray,
    predicted: FloatArray,
    *,
    dt_s: float,
    tolerance: Tolerance | None,
    hold_s: float = DIVERGENCE_HOLD_S,
) -> Agreement:
    """The agreement figures and verdict of one channel (measured and predicted both minus
    trim; the module docstring says how the noise enters).

    Within tolerance means the residual never stays outside the band for longer than
    ``hold_s``, as the divergence detector judges it.
    """
    m = np.array(measured, dtype=np.float64).reshape(1, -1)
    p = np.asarray(predicted, dtype=np.float64).reshape(1, -1)
    return agreement_rows(m, p, dt_s=dt_s, tolerances=[tolerance], hold_s=hold_s)[0]


def _lost(
    measured: FloatArray, flown: NDArray[np.bool_], diverged: NDArray[np.bool_],
    tolerance: Tolerance | None, dt_s: float, spiked: int,
) -> Agreement:  # fmt: skip
    """A channel with nothing to compare: not excited, or a prediction lost throughout."""
    nan = math.nan
    band = tolerance_band(tolerance, measured[flown])
    lost = bool(diverged.any())
    outside_s = longest_run(diverged) * dt_s if lost else nan
    verdict = DISAGREES if lost else NOT_EXCITED
    judged = False if lost else None
    return Agreement(
        nan, nan, nan, nan, nan, nan, band, outside_s, judged, nan, 0, nan,
        lost, verdict, spiked,
    )  # fmt: skip


def agreement_rows(
    measured: FloatArray,
    predicted: FloatArray,
    *,
    dt_s: float,
    tolerances: Sequence[Tolerance | None],
    hold_s: float = DIVERGENCE_HOLD_S,
) -> list[Agreement]:
    """``agreement`` of each row of 2-D arrays (one channel over one span a row, NaN padding
    ending a shorter one), all rows at once: the batch path's every maneuver in one call."""
    measured = np.array(measured, dtype=np.float64)
    predicted = np.asarray(predicted, dtype=np.float64)
    spikes = spike_rows(measured)
    measured[spikes] = np.nan  # excluded: a spike is the sensor, not the aircraft
    flown = np.isfinite(measured)
    # A prediction that is no number where the flight is one has diverged past the largest
    # float (an unstable model): outside any band, never left out of the verdict.
    diverged = flown & ~np.isfinite(predicted)
    keep = flown & ~diverged
    spiked = np.count_nonzero(spikes, axis=1)
    with np.errstate(over="ignore", invalid="ignore"):  # past the largest float: infinite
        residual = np.where(keep, measured - np.where(keep, predicted, 0.0), np.nan)
    noise = noise_rms_rows(residual)
    mk, pk, ek, kept = compact(keep, measured, predicted, np.abs(residual))
    finite = ~np.isnan(mk)
    peak_m = np.max(np.where(finite, np.abs(mk), 0.0), axis=1)
    peak_p = np.max(np.where(finite, np.abs(pk), 0.0), axis=1)
    scale = np.maximum(peak_m, peak_p)
    scale = np.where(scale > 0.0, scale, 1.0)
    lost = diverged.any(axis=1)
    moved = lost | np.where(np.isfinite(noise), peak_m > EXCITED_SIGMA * noise, peak_m > 0.0)
    bands = [
        widened(max(t.abs, t.rel * float(peak)) if t is not None else math.inf, float(n))
        for t, peak, n in zip(tolerances, peak_m, noise, strict=True)
    ]
    band = np.array(bands, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        outside = diverged | (keep & (np.abs(residual) > band[:, None]))
    outside_s = longest_runs(compact(flown, outside.astype(np.float64))[0] == 1.0) * dt_s
    within = outside_s <= hold_s
    judged = moved | ~within  # a model that leaves a quiet flight is wrong all the same
    m0, p0 = np.where(finite, mk / scale[:, None], 0.0), np.where(finite, pk / scale[:, None], 0.0)
    u = _theil_rows(m0, p0, kept)
    scaled_error = np.where(finite, ek / scale[:, None], 0.0)
    rms = scale * np.sqrt(np.sum(scaled_error**2, axis=1) / np.maximum(kept, 1))
    max_abs = np.max(np.where(finite, ek, -np.inf), axis=1)
    lag = _lag_rows(m0, p0, kept, dt_s)
    out: list[Agreement] = []
    for r, tol in enumerate(tolerances):
        if not kept[r]:
            out.append(_lost(measured[r], flown[r], diverged[r], tol, dt_s, int(spiked[r])))
            continue
        j = bool(judged[r])
        tic, bias, variance, covariance = (float(v) for v in u[r]) if j else (math.nan,) * 4
        out.append(Agreement(
            tic=tic,
            bias_proportion=bias,
            variance_proportion=variance,
            covariance_proportion=covariance,
            rms=float(rms[r]),
            max_abs=float(max_abs[r]),
            tolerance=float(band[r]),
            longest_outside_s=float(outside_s[r]),
            within_tolerance=bool(within[r]) if j else None,
            lag_s=float(lag[r]),
            frames=int(kept[r]),
            noise_rms=float(noise[r]),
            excited=bool(moved[r]),
            verdict=NOT_EXCITED if not j else AGREES if within[r] else DISAGREES,
            spikes_excluded=int(spiked[r]),
        ))  # fmt: skip
    return out


def _theil_rows(m: FloatArray, p: FloatArray, n: NDArray[np.intp]) -> FloatArray:
    """``theil`` of each row (scaled to at most 1, so that a sample near the largest float
    cannot overflow a square; zero past its ``n`` samples): (rows, 4)."""
    k = np.maximum(n, 1).astype(np.float64)
    valid = np.arange(m.shape[1]) < n[:, None]
    mse = np.sum((m - p) ** 2, axis=1) / k
    den = np.sqrt(np.sum(m**2, axis=1) / k) + np.sqrt(np.sum(p**2, axis=1) / k)
    mm, mp = np.sum(m, axis=1) / k, np.sum(p, axis=1) / k
    dm, dp = np.where(valid, m - mm[:, None], 0.0), np.where(valid, p - mp[:, None], 0.0)
    vm, vp = np.sum(dm**2, axis=1), np.sum(dp**2, axis=1)
    sm, sp = np.sqrt(vm / k), np.sqrt(vp / k)
    with np.errstate(invalid="ignore", divide="ignore"):
        rho = np.clip(np.sum(dm * dp, axis=1) / np.sqrt(vm * vp), -1.0, 1.0)
        rho = np.where((sm > 0) & (sp > 0), rho, 0.0)
        out = np.column_stack((
            np.sqrt(mse) / den, (mm - mp) ** 2 / mse, (sm - sp) ** 2 / mse,
            2.0 * (1.0 - rho) * sm * sp / mse,
        ))  # fmt: skip
    return np.where((mse == 0.0)[:, None], 0.0, out)


def _lag_rows(
    m: FloatArray, p: FloatArray, n: NDArray[np.intp], dt_s: float, max_lag_s: float = LAG_WINDOW_S
) -> FloatArray:
    """``best_lag_s`` of each row (scaled, zero past its ``n`` samples), every lag at once.
    Lag k pairs flight sample i + k with prediction sample i; the score is the correlation
    coefficient of the overlap, so that a short overlap is not penalized for fewer terms."""
    k = np.maximum(n, 1)[:, None].astype(np.float64)
    valid = np.arange(m.shape[1]) < n[:, None]
    m = np.where(valid, m - np.sum(m, axis=1, keepdims=True) / k, 0.0)
    p = np.where(valid, p - np.sum(p, axis=1, keepdims=True) / k, 0.0)
    top = round(max_lag_s / dt_s)
    lags = np.arange(-top, top + 1)
    width = m.shape[1]
    # every lag's dot product at once, by FFT cross-correlation: the flight against the
    # prediction, both zero-padded past the largest lag so that no product wraps around
    size = 1 << max(1, int(width + top)).bit_length()
    spectrum = np.fft.rfft(m, size, axis=1) * np.conj(np.fft.rfft(p, size, axis=1))
    dots = np.fft.irfft(spectrum, size, axis=1)[:, lags % size]  # k: sum of m[i + k] p[i]
    m2 = np.concatenate((np.zeros((m.shape[0], 1)), np.cumsum(m**2, axis=1)), axis=1)
    p2 = np.concatenate((np.zeros((p.shape[0], 1)), np.cumsum(p**2, axis=1)), axis=1)
    rows = np.arange(m.shape[0])[:, None]
    a = np.abs(lags)[None, :]
    nn = n[:, None]
    fits = a <= np.minimum(top, nn - 1)
    ka, kb = np.clip(nn - a, 0, None), np.minimum(a, nn)
    ahead = lags[None, :] >= 0
    m_norm = np.sqrt(np.where(ahead, m2[rows, nn] - m2[rows, kb], m2[rows, ka]))
    p_norm = np.sqrt(np.where(ahead, p2[rows, ka], p2[rows, nn] - p2[rows, kb]))
    norm = m_norm * p_norm
    with np.errstate(divide="ignore", invalid="ignore"):
        scores = np.where(fits & (norm > 0), dots / np.where(norm > 0, norm, 1.0), -np.inf)
    best = lags[np.argmax(scores, axis=1)] * dt_s
    flat = ~np.any(m != 0, axis=1) | ~np.any(p != 0, axis=1)
    return np.where(flat, 0.0, best).astype(np.float64)
