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
from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import NDArray

from overplot.compare.detectors import DIVERGENCE_HOLD_S
from overplot.compare.noise import excited, noise_rms, widened
from overplot.lti.card import Tolerance
from overplot.lti.statespace import FloatArray
from overplot.telemetry.spikes import find_spikes

AGREES, DISAGREES, NOT_EXCITED = "agrees", "disagrees", "not excited"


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
    # U and its proportions do not change with the signals' scale: scaled to at most 1, a
    # sample near the largest float (a telemetry spike of 1e155) cannot overflow a square.
    scale = _scale(measured, predicted)
    measured, predicted = measured / scale, predicted / scale
    error = measured - predicted
    mse = float(np.mean(error**2))
    denominator = math.sqrt(float(np.mean(measured**2))) + math.sqrt(float(np.mean(predicted**2)))
    if mse == 0.0:
        return 0.0, 0.0, 0.0, 0.0
    u = math.sqrt(mse) / denominator
    sm, sp = float(np.std(measured)), float(np.std(predicted))
    rho = float(np.corrcoef(measured, predicted)[0, 1]) if sm > 0 and sp > 0 else 0.0
    bias = (float(np.mean(measured)) - float(np.mean(predicted))) ** 2 / mse
    variance = (sm - sp) ** 2 / mse
    covariance = 2.0 * (1.0 - rho) * sm * sp / mse
    return u, bias, variance, covariance


def _scale(*signals: FloatArray) -> float:
    """The largest magnitude among finite signals (1 for signals of zeros)."""
    peak = max(float(np.max(np.abs(x))) if x.size else 0.0 for x in signals)
    return peak if peak > 0.0 else 1.0


def best_lag_s(
    measured: FloatArray, predicted: FloatArray, dt_s: float, *, max_lag_s: float = 0.5
) -> float:
    """The shift (s) of the prediction that best matches the flight, by cross-correlation of
    the mean-removed signals; positive when the flight lags the prediction."""
    scale = _scale(measured, predicted)  # the lag does not depend on the scale
    m = measured / scale - np.mean(measured / scale)
    p = predicted / scale - np.mean(predicted / scale)
    if not np.any(m) or not np.any(p):
        return 0.0
    n = len(m)
    max_lag = min(round(max_lag_s / dt_s), n - 1)
    lags = np.arange(-max_lag, max_lag + 1)
    # Lag k pairs flight sample i + k with prediction sample i; the correlation coefficient of
    # the overlap, so that a short overlap is not penalized for having fewer terms. All lags
    # at once: the prediction's shifted copies (zero-padded) against the flight.
    padded = np.concatenate((np.zeros(max_lag), p, np.zeros(max_lag)))
    shifted = np.lib.stride_tricks.sliding_window_view(padded, n)[::-1]  # row j: lag j - max
    dots = shifted @ m
    m2 = np.concatenate(([0.0], np.cumsum(m**2)))  # prefix sums of squares
    p2 = np.concatenate(([0.0], np.cumsum(p**2)))
    ahead = lags >= 0  # flight m[k:], prediction p[:n-k]; behind: m[:n+k], p[-k:]
    k = np.abs(lags)
    m_norm = np.sqrt(np.where(ahead, m2[n] - m2[k], m2[n - k]))
    p_norm = np.sqrt(np.where(ahead, p2[n - k], p2[n] - p2[k]))
    norm = m_norm * p_norm
    with np.errstate(divide="ignore", invalid="ignore"):
        scores = np.where(norm > 0, dots / np.where(norm > 0, norm, 1.0), -np.inf)
    return float(lags[int(np.argmax(scores))] * dt_s)


def tolerance_band(tolerance: Tolerance | None, measured: FloatArray) -> float:
    """The band the residual must stay in: the less restrictive of ``abs`` and ``rel`` times
    the largest measured magnitude; infinite when the channel has no tolerance."""
    if tolerance is None:
        return math.inf
    peak = float(np.max(np.abs(measured))) if measured.size else 0.0
    return max(tolerance.abs, tolerance.rel * peak)


def longest_run(flags: NDArray[np.bool_]) -> int:
    """The length of the longest run of True."""
    f = np.asarray(flags, dtype=bool).reshape(-1)
    if not f.any():
        return 0
    edges = np.flatnonzero(np.diff(np.concatenate(([False], f, [False])).astype(np.int8)))
    return int(np.max(edges[1::2] - edges[::2]))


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
    measured = np.array(measured, dtype=np.float64)
    predicted = np.asarray(predicted, dtype=np.float64)
    spikes = find_spikes(measured)
    measured[spikes] = np.nan  # excluded: a spike is the sensor, not the aircraft
    flown = np.isfinite(measured)
    # A prediction that is no number where the flight is one has diverged past the largest
    # float (an unstable model): outside any band, never left out of the verdict.
    diverged = flown & ~np.isfinite(predicted)
    keep = flown & ~diverged
    spiked = int(np.count_nonzero(spikes))
    if not keep.any():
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
    with np.errstate(over="ignore", invalid="ignore"):  # past the largest float: infinite
        residual = np.where(keep, measured - np.where(keep, predicted, 0.0), np.nan)
    noise = noise_rms(residual)
    moved = bool(diverged.any()) or excited(measured[keep], noise)
    band = widened(tolerance_band(tolerance, measured[keep]), noise)
    scale = _scale(measured[keep], predicted[keep])
    error = np.abs(residual)
    outside = diverged | (keep & (error > band))
    outside_s = longest_run(outside[flown]) * dt_s
    within = outside_s <= hold_s
    judged = moved or not within  # a model that leaves a quiet flight is wrong all the same
    measured, predicted, error = measured[keep], predicted[keep], error[keep]
    u, bias, variance, covariance = theil(measured, predicted) if judged else (math.nan,) * 4
    return Agreement(
        tic=u,
        bias_proportion=bias,
        variance_proportion=variance,
        covariance_proportion=covariance,
        rms=scale * float(np.sqrt(np.mean((error / scale) ** 2))),
        max_abs=float(np.max(error)),
        tolerance=band,
        longest_outside_s=outside_s,
        within_tolerance=within if judged else None,
        lag_s=best_lag_s(measured, predicted, dt_s),
        frames=int(measured.size),
        noise_rms=noise,
        excited=moved,
        verdict=NOT_EXCITED if not judged else AGREES if within else DISAGREES,
        spikes_excluded=spiked,
    )
