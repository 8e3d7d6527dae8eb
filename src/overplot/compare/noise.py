"""A channel's measurement noise, and the judgement made against it: excited or not, and the
tolerance band widened by the noise.

One estimator serves the trim window (at initialize) and the residual over a maneuver: the
rms of the trace's second differences over sqrt(6), the differences first cleared of
outliers by their median absolute deviation. Why second differences: a trim window is not
perfectly still (a phugoid, a slow drift) and a model error drifts slowly over a maneuver;
the second difference of a smooth signal is its curvature times dt^2, orders below the
noise at telemetry rates, while white noise of rms sigma gives differences of rms
sqrt(6) sigma (``x[k+1] - 2 x[k] + x[k-1]``: 1 + 4 + 1). Why clipped and then the rms rather
than the MAD itself: a spike (the paper's sideslip) must not count, and the MAD of quantized
data jumps from one multiple of the quantization step to the next (an error of a third at
noise three steps wide), while the rms of the inliers measures quantization's lsb^2/12 as
the noise it is. The noise is taken white: a sensor's own low-pass filter makes it read low.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from overplot.lti.statespace import FloatArray
from overplot.telemetry.rows import row_median
from overplot.telemetry.spikes import MAD_TO_SIGMA

SECOND_DIFFERENCE_GAIN = math.sqrt(6.0)
"""White noise of rms sigma has second differences of rms sqrt(6) sigma."""
CLIP_SIGMA = 5.0
"""Second differences beyond this many robust sigmas are outliers (spikes), not noise."""
EXCITED_SIGMA = 5.0
"""A channel is excited when its response (measured minus trim, spikes excluded) leaves
trim by more than this many noise sigmas. Gaussian noise passes 5 sigma once in 1.7 million
samples, so a quiet channel of a 10-minute maneuver at 40 Hz (24,000 samples) reads `not
excited` 99 times in 100; and a response under 5 sigma leaves no room to tell a model error
from the noise (the band below alone is 3 sigma wide)."""
BAND_NOISE_SIGMA = 3.0
"""The tolerance band is widened by this many noise sigmas, root-sum-square: the residual is
model error plus noise, and independent errors add in quadrature. Noise leaves 3 sigma 0.27 %
of the time, never for the ten frames of the divergence hold time."""
MIN_SAMPLES = 8
"""Fewer finite samples than this estimate no noise (NaN)."""


def noise_rms(trace: ArrayLike) -> float:
    """The rms of the white noise on ``trace`` (module docstring); NaN samples are left out
    (the differences across them too), NaN when fewer than ``MIN_SAMPLES`` remain."""
    return float(noise_rms_rows(np.asarray(trace, dtype=np.float64).reshape(1, -1))[0])


def noise_rms_rows(traces: FloatArray) -> FloatArray:
    """``noise_rms`` of each row of a 2-D array (NaN padding ends a shorter row)."""
    x = np.asarray(traces, dtype=np.float64)
    d2 = x[:, 2:] - 2.0 * x[:, 1:-1] + x[:, :-2]
    finite = np.isfinite(d2)
    centre = row_median(d2)
    off = np.abs(d2 - centre[:, None])
    scale = MAD_TO_SIGMA * row_median(off)
    with np.errstate(invalid="ignore"):
        inlier = finite & np.where(
            (scale > 0)[:, None], off <= CLIP_SIGMA * scale[:, None], d2 == centre[:, None]
        )
    count = np.count_nonzero(inlier, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        rms = np.sqrt(np.sum(np.where(inlier, d2, 0.0) ** 2, axis=1) / count)
    enough = np.count_nonzero(finite, axis=1) >= MIN_SAMPLES - 2
    return np.where(enough, rms, np.nan) / SECOND_DIFFERENCE_GAIN


def excited(response: ArrayLike, noise: float) -> bool:
    """Whether ``response`` (measured minus trim) leaves trim by more than ``EXCITED_SIGMA``
    noise sigmas anywhere; with no noise estimate, any response at all excites."""
    r = np.asarray(response, dtype=np.float64)
    r = r[np.isfinite(r)]
    if not r.size:
        return False
    peak = float(np.max(np.abs(r)))
    return peak > EXCITED_SIGMA * noise if math.isfinite(noise) else peak > 0.0


def widened(band: float, noise: float) -> float:
    """A tolerance band widened by the noise: ``sqrt(band^2 + (3 sigma)^2)``
    (``BAND_NOISE_SIGMA``); unchanged without a noise estimate."""
    if not math.isfinite(noise):
        return band
    return math.hypot(band, BAND_NOISE_SIGMA * noise)
