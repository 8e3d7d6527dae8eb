"""Quick-look frequency and damping of a maneuver's response (methods.md, "Quick-look
frequency and damping").

Two ways, for the flight, linear and nonlinear traces side by side:

- **Second-order fit** (a low-order equivalent system): the response to the maneuver's input
  is fitted by ``(b1 s + b0) / (s^2 + 2 zeta wn s + wn^2)`` (optionally times a real pole,
  for a roll-rate response that carries the roll mode), plus the free response of the same
  modes from an initial condition and a constant offset. For given ``(wn, zeta)`` the fit is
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
from scipy.signal import lfilter

from overplot.analysis.hold import triangle_hold
from overplot.analysis.information import fit_sigmas
from overplot.errors import ModelError
from overplot.lti.statespace import FloatArray, StateSpace

METHODS = ("fit", "log_decrement", "auto")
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


def _basis(wn: float, zeta: float, pole: float | None, dt: float) -> StateSpace:
    """States ``x1 = u / (s^2 + 2 zeta wn s + wn^2)``, ``x2 = s x1`` (and ``x3 = u / (s +
    pole)``), all observed: any proper numerator over these poles is a sum of them."""
    n = 2 if pole is None else 3
    A = np.zeros((n, n))
    A[0, 1] = 1.0
    A[1, 0], A[1, 1] = -(wn**2), -2.0 * zeta * wn
    B = np.zeros((n, 1))
    B[1, 0] = 1.0
    if pole is not None:
        A[2, 2], B[2, 0] = -pole, 1.0
    names = [f"x{i}" for i in range(n)]
    continuous = StateSpace(A, B, np.eye(n), np.zeros((n, 1)), states=names, inputs=["u"],
                            outputs=[f"y{i}" for i in range(n)])  # fmt: skip
    return triangle_hold(continuous, dt)


def _block_responses(phi: FloatArray, now: FloatArray, following: FloatArray,
                     u: FloatArray) -> list[FloatArray]:  # fmt: skip
    """The states of ``x[k+1] = phi x[k] + now u[k] + following u[k+1]`` (x[0] = 0) for a
    2x2 or 1x1 block, as recursive filters with the closed-form transfer functions
    ``adj(zI - phi) b / det(zI - phi)`` (``scipy.signal.lfilter``)."""
    if phi.shape == (1, 1):
        den = np.array([1.0, -phi[0, 0]])
        return [np.asarray(lfilter([following[0], now[0]], den, u), dtype=np.float64)]
    (a, b), (c, d) = phi
    den = np.array([1.0, -(a + d), a * d - b * c])
    # adj(zI - phi) = [[z - d, b], [c, z - a]]; applied to a vector v, as polynomials in z
    # (highest power first): state 0 gets [v0, b v1 - d v0], state 1 [v1, c v0 - a v1].

    def numerator(state: int, v: FloatArray) -> FloatArray:
        if state == 0:
            return np.array([v[0], b * v[1] - d * v[0]])
        return np.array([v[1], c * v[0] - a * v[1]])

    # "following" acts one sample ahead: its numerator times z.
    return [
        np.asarray(
            lfilter(
                np.append(numerator(i, following), 0.0) + np.append(0.0, numerator(i, now)), den, u
            ),
            dtype=np.float64,
        )
        for i in range(2)
    ]


def _design(u: FloatArray, wn: float, zeta: float, pole: float | None, dt: float,
            free: bool) -> FloatArray:  # fmt: skip
    """The fit's columns: each basis state's forced response, (its free responses,) and 1.

    The basis model is block diagonal (the oscillatory pair, the real pole), so its
    responses are small recursive filters: the fit evaluates hundreds of candidate modes,
    and a filter per column is far quicker than a general state-space simulation."""
    discrete = _basis(wn, zeta, pole, dt)
    phi, now, following = discrete.A, discrete.B[:, 0], discrete.B[:, 1]
    blocks = [slice(0, 2)] + ([slice(2, 3)] if pole is not None else [])
    impulse = np.zeros(u.size + 1)
    impulse[0] = 1.0
    columns = []
    for block in blocks:
        columns += _block_responses(phi[block, block], now[block], following[block], u)
    if free:
        for block in blocks:
            size = block.stop - block.start
            for j in range(size):
                # x[k] = phi^k e_j: the response to an impulse entering x[1], one sample on.
                unit = np.zeros(size)
                unit[j] = 1.0
                responses = _block_responses(phi[block, block], unit, np.zeros(size), impulse)
                columns += [r[1:] for r in responses]
    columns.append(np.ones(u.size))
    return np.column_stack(columns)


def fit_second_order(
    t_s: ArrayLike,
    u: ArrayLike,
    y: ArrayLike,
    *,
    real_pole: bool = False,
    initial_condition: bool = True,
) -> ModeEstimate:
    """Fit a second-order (or second-order times first-order) model to a response.

    Parameters
    ----------
    t_s
        Uniform sample times, s.
    u, y
        The input and the response, as perturbations from trim; NaN response samples are
        left out.
    real_pole
        Add a real pole (a roll-rate response to aileron carries the roll mode).
    initial_condition
        Let the modes start from a free initial condition (a window that does not begin
        at rest).

    Returns
    -------
    ModeEstimate
        ``method = "fit"``, ``quality`` the fit's coefficient of determination.
    """
    t = np.asarray(t_s, dtype=np.float64).reshape(-1)
    dt = _sample_interval(t)
    inputs = np.asarray(u, dtype=np.float64).reshape(-1)
    trace = np.asarray(y, dtype=np.float64).reshape(-1)
    if not (inputs.size == trace.size == t.size):
        raise ModelError(
            f"t, u and y must have one length; got {t.size}, {inputs.size}, {trace.size}"
        )
    keep = np.isfinite(trace)
    target = trace[keep]
    spread = float(np.sum((target - target.mean()) ** 2))
    if spread == 0.0:
        raise ModelError("the response does not move; there is nothing to fit")

    def unpack(x: FloatArray) -> tuple[float, float, float | None]:
        return math.exp(x[0]), float(x[1]), (math.exp(x[2]) if real_pole else None)

    def residual(x: FloatArray) -> FloatArray:
        wn, zeta, pole = unpack(x)
        design = _design(inputs, wn, zeta, pole, dt, initial_condition)[keep]
        coefficients = np.linalg.lstsq(design, target, rcond=None)[0]
        out: FloatArray = design @ coefficients - target
        return out

    poles = (0.5, 1.5, 4.0, 10.0) if real_pole else (1.0,)
    grid: list[FloatArray] = [
        np.array([math.log(wn), zeta, math.log(pole)][: 3 if real_pole else 2])
        for wn in np.geomspace(*WN_RANGE_RADPS, 24)
        for zeta in (0.05, 0.15, 0.3, 0.5, 0.7, 1.0)
        for pole in poles
    ]
    start = min(grid, key=lambda x: float(np.sum(residual(x) ** 2)))
    lower = [math.log(WN_RANGE_RADPS[0]), ZETA_RANGE[0]] + ([math.log(0.05)] if real_pole else [])
    upper = [math.log(WN_RANGE_RADPS[1]), ZETA_RANGE[1]] + ([math.log(100.0)] if real_pole else [])
    solution = least_squares(residual, start, bounds=(lower, upper), x_scale=1.0)
    wn, zeta, pole = unpack(solution.x)
    final = residual(solution.x)
    edge = 1e-6 * (np.asarray(upper) - np.asarray(lower))
    pinned = (solution.x <= np.asarray(lower) + edge) | (solution.x >= np.asarray(upper) - edge)
    names = ("wn", "zeta", "pole")[: pinned.size]
    at_bound = tuple(name for name, hit in zip(names, pinned, strict=True) if hit)
    columns = _design(inputs, wn, zeta, pole, dt, initial_condition).shape[1]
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
) -> dict[str, ModeEstimate]:
    """Natural frequency and damping of each response to one input, per source.

    Parameters
    ----------
    t_s, u
        Sample times (s) and the input (perturbation from trim) over the maneuver window.
    responses
        Source name -> response trace (perturbation), e.g. ``{"flight": ..., "linear": ...}``.
    method
        ``"fit"`` (every source alike, the default for side-by-side comparison),
        ``"log_decrement"`` (raises where there are too few overshoots), or ``"auto"``
        (the log decrement where it has enough overshoots, the fit elsewhere).
    real_pole
        For the fit: add a real pole (roll-rate responses).
    """
    if method not in METHODS:
        raise ModelError(f"method must be one of {METHODS}, got {method!r}")
    start_s = input_end_s(t_s, u)
    results = {}
    for source, trace in responses.items():
        if method != "fit":
            try:
                results[source] = log_decrement(t_s, trace, start_s=start_s)
                continue
            except ModelError:
                if method == "log_decrement":
                    raise
        results[source] = fit_second_order(t_s, u, trace, real_pole=real_pole)
    return results
