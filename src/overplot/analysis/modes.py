"""Quick-look frequency and damping of a maneuver's response (methods.md, "Quick-look
frequency and damping").

Two ways, for the flight, linear and nonlinear traces side by side:

- **Second-order fit** (a low-order equivalent system): the response to the maneuver's input
  is fitted by ``(b1 s + b0) / (s^2 + 2 zeta wn s + wn^2)`` (optionally times a real pole,
  for a roll-rate response that carries the roll mode, with an integrator beside it for the
  spiral: ``mode_kernels.residual``), plus the free response of the same modes from an
  initial condition and a constant offset. For given ``(wn, zeta)`` the fit is
  linear in everything else, so that part is solved exactly and only ``(wn, zeta)`` are
  searched (variable projection: a grid for the start, then ``scipy.optimize.least_squares``).
  Robust on short, well-damped responses.
- **Log decrement** of the free response after the input: successive peaks (measured from
  trim, one per half cycle between zero crossings) decay as ``exp(-zeta wn t)``; the decay rate
  is the slope of ``ln |peak|`` against time (a least-squares line through all the peaks,
  which for two peaks ``N`` cycles apart is ``delta = ln(x(t) / x(t + N Td)) / N``), the
  damped period twice the mean spacing of the peaks; then ``zeta = delta / sqrt(4 pi^2 +
  delta^2)``, ``wn = wd / sqrt(1 - zeta^2)``. Needs about three overshoots.

The log decrement sees the free response as flown, feedback included (the closed-loop
mode); the fit sees the transfer from the input given (the bare airframe's, when the input is
a surface position).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import least_squares

from overplot.analysis.information import fit_sigmas
from overplot.analysis.mode_kernels import best_start, design_columns
from overplot.analysis.mode_kernels import residual as basis_residual
from overplot.errors import ModelError
from overplot.lti.statespace import FloatArray

METHODS = ("fit", "log_decrement", "auto")
HOLDS = ("triangle", "zoh")
"""How the fit joins the input's samples: straight lines (a measured input, the samples of a
smooth motion: ``hold.py``), or each held to the next (a discrete model's own simulation)."""
WN_RANGE_RADPS = (0.3, 30.0)
"""The natural frequencies a fit searches (rad/s)."""
ZETA_RANGE = (-0.5, 2.0)
MIN_OVERSHOOTS = 3
PEAK_SIGMA = 5.0
"""A peak counts when it stands this many noise standard deviations clear of trim."""
INPUT_QUIET_FRACTION = 0.05
"""The free response starts where the input last exceeds this fraction of its peak."""


@dataclass(frozen=True)
class ModeEstimate:
    """Natural frequency and damping ratio of one trace's dominant oscillatory mode.

    ``quality`` is the coefficient of determination: of the fit over the window (method
    ``"fit"``), or of the straight line through ``ln |peak|`` (``"log_decrement"``).
    ``rms`` is the fit's residual rms in the trace's unit (0 for a log decrement);
    ``overshoots`` the peaks the log decrement used (0 for a fit); ``pole_radps`` the fit's
    real pole where it had one (a roll-rate response: the roll mode, time constant ``1 /
    pole_radps``); ``at_bound`` the fit's parameters (``wn``, ``zeta``, ``pole``) that ended
    on the edge of their search range: there the number is the range's, not the response's.
    ``wn_sigma_radps`` and ``zeta_sigma`` are the fit's standard deviations
    (``information.fit_sigmas``; None for a log decrement).
    """

    wn_radps: float
    zeta: float
    method: str
    quality: float
    rms: float
    overshoots: int
    pole_radps: float | None = None
    wn_sigma_radps: float | None = None
    zeta_sigma: float | None = None
    at_bound: tuple[str, ...] = ()

    @property
    def wd_radps(self) -> float:
        """The damped frequency (0 when not oscillatory)."""
        return self.wn_radps * math.sqrt(max(0.0, 1.0 - self.zeta**2))

    @property
    def period_s(self) -> float:
        return 2.0 * math.pi / self.wd_radps if self.wd_radps > 0 else math.inf


def _sample_interval(t_s: FloatArray) -> float:
    steps = np.diff(t_s)
    dt = float(np.median(steps))
    if not dt > 0 or np.max(np.abs(steps - dt)) > 1e-3 * dt:
        raise ModelError("the samples must be uniformly spaced in time")
    return dt


def fit_second_order(
    t_s: ArrayLike,
    u: ArrayLike,
    y: ArrayLike,
    *,
    real_pole: bool = False,
    initial_condition: bool = True,
    hold: str = "triangle",
) -> ModeEstimate:
    """Fit a second-order (or second-order times first-order) model to a response.

    Parameters
    ----------
    t_s
        Uniform sample times, s.
    u, y
        The input (or inputs: samples by inputs, each driving the same modes; one that does
        not move is left out) and the response, as perturbations from trim; NaN response
        samples are left out.
    real_pole
        Add a real pole (a roll-rate response to aileron carries the roll mode).
    initial_condition
        Let the modes start from a free initial condition (a window that does not begin
        at rest).
    hold
        ``HOLDS``: the triangle hold for measured inputs, ``"zoh"`` where the response is a
        discrete (zero-order-hold) model's to these very samples, as a card's simulation is.

    Returns
    -------
    ModeEstimate
        ``method = "fit"``, ``quality`` the fit's coefficient of determination.
    """
    t = np.asarray(t_s, dtype=np.float64).reshape(-1)
    dt = _sample_interval(t)
    inputs = np.asarray(u, dtype=np.float64)
    inputs = inputs.reshape(-1, 1) if inputs.ndim == 1 else inputs
    trace = np.asarray(y, dtype=np.float64).reshape(-1)
    if not (inputs.shape[0] == trace.size == t.size):
        raise ModelError(
            f"t, u and y must have one length; got {t.size}, {inputs.shape[0]}, {trace.size}"
        )
    moving = np.ptp(inputs, axis=0) > 0
    inputs = np.ascontiguousarray(inputs[:, moving] if np.any(moving) else inputs[:, :1])
    if hold not in HOLDS:
        raise ModelError(f"hold must be one of {HOLDS}, got {hold!r}")
    zoh = hold == "zoh"
    keep = np.isfinite(trace)
    target = trace[keep]
    spread = float(np.sum((target - target.mean()) ** 2))
    if spread == 0.0:
        raise ModelError("the response does not move; there is nothing to fit")

    def unpack(x: FloatArray) -> tuple[float, float, float | None]:
        return math.exp(x[0]), float(x[1]), (math.exp(x[2]) if real_pole else None)

    def residual(x: FloatArray) -> FloatArray:
        out: FloatArray = basis_residual(
            np.asarray(x, dtype=np.float64), inputs, keep, target, dt, real_pole,
            initial_condition, zoh,
        )  # fmt: skip
        return out

    poles = (0.5, 1.5, 4.0, 10.0) if real_pole else (1.0,)
    grid = np.array(
        [
            [math.log(wn), zeta, math.log(pole)][: 3 if real_pole else 2]
            for wn in np.geomspace(*WN_RANGE_RADPS, 24)
            for zeta in (0.05, 0.15, 0.3, 0.5, 0.7, 1.0)
            for pole in poles
        ]
    )
    start = grid[best_start(grid, inputs, keep, target, dt, real_pole, initial_condition, zoh)]
    lower = [math.log(WN_RANGE_RADPS[0]), ZETA_RANGE[0]] + ([math.log(0.05)] if real_pole else [])
    upper = [math.log(WN_RANGE_RADPS[1]), ZETA_RANGE[1]] + ([math.log(100.0)] if real_pole else [])
    solution = least_squares(residual, start, bounds=(lower, upper), x_scale=1.0)
    wn, zeta, pole = unpack(solution.x)
    final = residual(solution.x)
    edge = 1e-6 * (np.asarray(upper) - np.asarray(lower))
    pinned = (solution.x <= np.asarray(lower) + edge) | (solution.x >= np.asarray(upper) - edge)
    names = ("wn", "zeta", "pole")[: pinned.size]
    at_bound = tuple(name for name, hit in zip(names, pinned, strict=True) if hit)
    columns = design_columns(real_pole, initial_condition, inputs.shape[1])
    wn_sigma, zeta_sigma = fit_sigmas(solution.jac, final, wn, linear_parameters=columns)
    return ModeEstimate(
        wn_radps=wn,
        zeta=zeta,
        method="fit",
        quality=1.0 - float(np.sum(final**2)) / spread,
        rms=float(np.sqrt(np.mean(final**2))),
        overshoots=0,
        pole_radps=pole,
        at_bound=at_bound,
        wn_sigma_radps=wn_sigma,
        zeta_sigma=zeta_sigma,
    )


def _noise_sigma(trace: FloatArray) -> float:
    """The trace's noise, from the median absolute first difference (robust to the motion)."""
    steps = np.diff(trace)
    return 1.4826 * float(np.median(np.abs(steps - np.median(steps)))) / math.sqrt(2.0)


def _peaks(t: FloatArray, trace: FloatArray, sigma: float) -> list[tuple[float, float]]:
    """One (time, value) per complete half cycle: the extreme between zero crossings (with
    hysteresis of 3 sigma), refined by a parabola through it and its neighbours."""
    band = 3.0 * sigma
    sign = 0
    segments: list[tuple[int, int, int]] = []  # (sign, first index, last index)
    begin = 0
    for k, value in enumerate(trace):
        now = 1 if value > band else -1 if value < -band else sign
        if now != sign:
            if sign != 0:
                segments.append((sign, begin, k - 1))
            sign, begin = now, k
    if sign != 0:
        segments.append((sign, begin, trace.size - 1))
    peaks = []
    for index, (sign, first, last) in enumerate(segments):
        k = first + int(np.argmax(sign * trace[first : last + 1]))
        if k in (0, trace.size - 1) or (index == len(segments) - 1 and k == last):
            continue  # a half cycle cut off by the window's ends: its peak is not a peak
        a, b, c = trace[k - 1], trace[k], trace[k + 1]
        curvature = a - 2.0 * b + c
        shift = 0.5 * (a - c) / curvature if curvature != 0 else 0.0
        dt = t[1] - t[0]
        peaks.append((float(t[k] + shift * dt), float(b - 0.25 * (a - c) * shift)))
    return peaks


def log_decrement(
    t_s: ArrayLike, y: ArrayLike, *, start_s: float | None = None,
    min_overshoots: int = MIN_OVERSHOOTS,
) -> ModeEstimate:  # fmt: skip
    """Frequency and damping from the peaks of a free response (module docstring).

    ``y`` is the response as a perturbation from trim; only samples from ``start_s`` (the end
    of the input) on are used. Raises ``ValueError`` when fewer than ``min_overshoots``
    peaks stand clear of the noise.
    """
    t = np.asarray(t_s, dtype=np.float64).reshape(-1)
    trace = np.asarray(y, dtype=np.float64).reshape(-1)
    _sample_interval(t)
    keep = t >= (t[0] if start_s is None else start_s)
    t, trace = t[keep], trace[keep]
    bad = ~np.isfinite(trace)
    if np.any(bad):
        trace = trace.copy()
        trace[bad] = np.interp(t[bad], t[~bad], trace[~bad])
    sigma = _noise_sigma(trace)
    peaks = _peaks(t, trace, sigma)
    clear = []
    for time, value in peaks:  # the run of peaks that stand clear of the noise
        if abs(value) < PEAK_SIGMA * sigma:
            break
        clear.append((time, value))
    if len(clear) < min_overshoots:
        raise ModelError(
            f"the log decrement needs {min_overshoots} overshoots clear of the noise, found "
            f"{len(clear)}"
        )
    times = np.array([p[0] for p in clear])
    logs = np.log(np.abs([p[1] for p in clear]))
    slope, intercept = np.polyfit(times, logs, 1)
    fitted = slope * times + intercept
    spread = float(np.sum((logs - logs.mean()) ** 2))
    quality = 1.0 - float(np.sum((logs - fitted) ** 2)) / spread if spread > 0 else 1.0
    period_s = 2.0 * float(np.mean(np.diff(times)))
    delta = -slope * period_s
    zeta = float(delta / math.sqrt(4.0 * math.pi**2 + delta**2))
    wd = 2.0 * math.pi / period_s
    return ModeEstimate(
        wn_radps=wd / math.sqrt(1.0 - zeta**2),
        zeta=zeta,
        method="log_decrement",
        quality=quality,
        rms=0.0,
        overshoots=len(clear),
    )


def input_end_s(t_s: ArrayLike, u: ArrayLike) -> float:
    """When the input last leaves ``INPUT_QUIET_FRACTION`` of its peak: the free response
    starts there."""
    t = np.asarray(t_s, dtype=np.float64).reshape(-1)
    inputs = np.abs(np.asarray(u, dtype=np.float64).reshape(-1))
    active = np.nonzero(inputs > INPUT_QUIET_FRACTION * float(np.max(inputs)))[0]
    return float(t[active[-1]]) if active.size else float(t[0])


def frequency_and_damping(
    t_s: ArrayLike,
    u: ArrayLike,
    responses: Mapping[str, ArrayLike],
    *,
    method: str = "fit",
    real_pole: bool = False,
    hold: str | Mapping[str, str] = "triangle",
) -> dict[str, ModeEstimate]:
    """Natural frequency and damping of each response to one input, per source.

    Parameters
    ----------
    t_s, u
        Sample times (s) and the input (perturbation from trim) over the maneuver window, or
        the inputs (samples by inputs, the first the mode's own: the free response starts
        where it ends).
    responses
        Source name -> response trace (perturbation), e.g. ``{"flight": ..., "linear": ...}``.
    method
        ``"fit"`` (every source alike, the default for side-by-side comparison),
        ``"log_decrement"`` (raises where there are too few overshoots), or ``"auto"``
        (the log decrement where it has enough overshoots, the fit elsewhere).
    real_pole
        For the fit: add a real pole (roll-rate responses).
    hold
        For the fit: as ``fit_second_order``'s, or per source (``"triangle"`` where not
        given).
    """
    if method not in METHODS:
        raise ModelError(f"method must be one of {METHODS}, got {method!r}")
    first = np.asarray(u, dtype=np.float64)
    start_s = input_end_s(t_s, first if first.ndim == 1 else first[:, 0])
    results = {}
    for source, trace in responses.items():
        if method != "fit":
            try:
                results[source] = log_decrement(t_s, trace, start_s=start_s)
                continue
            except ModelError:
                if method == "log_decrement":
                    raise
        held = hold if isinstance(hold, str) else hold.get(source, "triangle")
        results[source] = fit_second_order(t_s, u, trace, real_pole=real_pole, hold=held)
    return results
