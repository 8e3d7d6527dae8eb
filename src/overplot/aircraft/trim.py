"""Trim: the controls and free states that zero the state derivatives at a flight condition.

Three trims of Stevens, Lewis & Johnson, *Aircraft Control and Simulation*, 3rd ed. (2015),
Section 3.6, all at flight-path angle gamma = 0:

- straight and level: wings level, p = q = r = 0;
- steady coordinated turn at a heading rate ``psi_dot`` (positive to the right): the bank
  angle from the turn-coordination constraint at gamma = 0 (eq. 3.6-7)
  ``tan(phi) = G cos(beta) / (cos(alpha) - G sin(alpha) sin(beta))``, ``G = psi_dot vt / g``;
  theta from the rate-of-climb constraint at gamma = 0
  ``tan(theta) = (sin(phi) sin(beta) + cos(phi) sin(alpha) cos(beta)) / (cos(alpha) cos(beta))``;
  body rates from the Euler rates ``(0, 0, psi_dot)``;
- symmetric pull-up at the instant gamma = 0: wings level, ``q = theta_dot`` given,
  ``p = r = 0``, so theta = alpha.

In each, the unknowns are alpha, beta (free: the solver finds the sideslip the asymmetries
ask for) and every control; the equations are the derivatives of vt, alpha, beta, p, q and r.
States beyond the rigid body's (the F-16's engine power) are set in equilibrium with the
controls by the aircraft's ``equilibrium_states``. ``scipy.optimize.least_squares`` solves;
success is decided by the residual, never by the optimizer's flag alone.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from overplot.aircraft.atmosphere import mach_to_vt_fps
from overplot.aircraft.model import (
    AircraftModel,
    Configurable,
    FlightCondition,
    FloatArray,
    HasDataRanges,
    HasEquilibriumStates,
    HasGravity,
    HasSurfaceLimits,
    TrimPoint,
)
from overplot.errors import AircraftError, TrimError
from overplot.units import DEG_PER_RAD, RAD_PER_DEG

RIGID_BODY_STATES = (
    "vt_fps", "alpha_rad", "beta_rad", "phi_rad", "theta_rad", "psi_rad",
    "p_radps", "q_radps", "r_radps", "pn_ft", "pe_ft", "alt_ft",
)  # fmt: skip
TRIMMED_STATES = ("vt_fps", "alpha_rad", "beta_rad", "p_radps", "q_radps", "r_radps")
"""The states whose derivatives a trim zeroes (with any engine states)."""

DEFAULT_TOLERANCE = 1e-6
"""Largest accepted residual: the 2-norm of the trimmed derivatives (ft/s², rad/s², %/s)."""

STANDARD_GRAVITY_FPS2 = 9.80665 / 0.3048
"""Gravity for an aircraft that does not state its own ``gravity_fps2``."""
DEFAULT_ALPHA_RANGE_DEG = (-10.0, 45.0)
"""The alpha data range assumed for an aircraft without ``valid_ranges``."""
ALPHA_MARGIN_DEG = 5.0
"""How far (one table cell) beyond the aerodynamic data a trim's alpha may go. The
textbook's own Table 3.6-2 trims at 45.6 deg, past its 45 deg data; further out the
tables' linear extrapolation is no longer data."""


def configured_aircraft(aircraft: AircraftModel, condition: FlightCondition) -> AircraftModel:
    """The aircraft at the condition's CG and weight, if the condition gives them."""
    if condition.xcg is None and condition.weight_lb is None:
        return aircraft
    if not isinstance(aircraft, Configurable):
        raise ValueError(
            f"{aircraft.name} cannot be set to xcg={condition.xcg}, "
            f"weight_lb={condition.weight_lb}: it has no with_configuration()"
        )
    return aircraft.with_configuration(xcg=condition.xcg, weight_lb=condition.weight_lb)


def data_ranges(aircraft: AircraftModel) -> Mapping[str, tuple[float, float]]:
    """Where the aircraft's data are data, by variable; none known for an aircraft that does
    not say (``HasDataRanges``)."""
    return aircraft.valid_ranges if isinstance(aircraft, HasDataRanges) else {}


def condition_vt_fps(condition: FlightCondition) -> float:
    """True airspeed of a condition: as given, or from Mach by the 1976 standard atmosphere."""
    if condition.vt_fps is not None:
        return float(condition.vt_fps)
    assert condition.mach is not None  # FlightCondition guarantees one of the two
    return mach_to_vt_fps(condition.mach, condition.alt_ft)


def coordinated_bank_rad(
    alpha_rad: float, beta_rad: float, vt_fps: float, turn_rate_radps: float, g_fps2: float
) -> float:
    """Bank angle of a steady coordinated turn at gamma = 0 (Stevens, Lewis & Johnson 2015,
    Section 3.6, eq. 3.6-7): ``tan(phi) = G cos(beta) / (cos(alpha) - G sin(alpha)
    sin(beta))`` with ``G = psi_dot vt / g``; positive (right wing down) for a right turn."""
    big_g = turn_rate_radps * vt_fps / g_fps2
    return math.atan2(
        big_g * math.cos(beta_rad),
        math.cos(alpha_rad) - big_g * math.sin(alpha_rad) * math.sin(beta_rad),
    )


def level_pitch_rad(alpha_rad: float, beta_rad: float, phi_rad: float) -> float:
    """Pitch attitude for gamma = 0 (the rate-of-climb constraint of Stevens, Lewis & Johnson
    2015, Section 3.6, at gamma = 0): ``tan(theta) = b / a``, ``a = cos(alpha) cos(beta)``,
    ``b = sin(phi) sin(beta) + cos(phi) sin(alpha) cos(beta)``."""
    cos_beta = math.cos(beta_rad)
    a = math.cos(alpha_rad) * cos_beta
    b = math.sin(phi_rad) * math.sin(beta_rad) + math.cos(phi_rad) * math.sin(alpha_rad) * cos_beta
    return math.atan2(b, a)


@dataclass(frozen=True)
class _Problem:
    """One trim, set up: which aircraft, where, and how unknowns map to a state."""

    aircraft: AircraftModel
    condition: FlightCondition
    vt_fps: float
    g_fps2: float
    state_index: Mapping[str, int]
    extra_states: tuple[str, ...]

    def state_and_controls(self, z: FloatArray) -> tuple[FloatArray, FloatArray]:
        alpha, beta = float(z[0]), float(z[1])
        u = np.array(z[2:], dtype=np.float64)
        kind = self.condition.kind
        phi = 0.0
        p = q = r = 0.0
        if kind == "turn":
            rate = self.condition.turn_rate_radps
            phi = coordinated_bank_rad(alpha, beta, self.vt_fps, rate, self.g_fps2)
        theta = level_pitch_rad(alpha, beta, phi)
        if kind == "turn":
            # Body rates of the Euler rates (phi_dot, theta_dot, psi_dot) = (0, 0, rate).
            p = -rate * math.sin(theta)
            q = rate * math.sin(phi) * math.cos(theta)
            r = rate * math.cos(phi) * math.cos(theta)
        elif kind == "pull-up":
            q = self.condition.pull_up_radps
        values = {
            "vt_fps": self.vt_fps, "alpha_rad": alpha, "beta_rad": beta, "phi_rad": phi,
            "theta_rad": theta, "psi_rad": 0.0, "p_radps": p, "q_radps": q, "r_radps": r,
            "pn_ft": 0.0, "pe_ft": 0.0, "alt_ft": float(self.condition.alt_ft),
        }  # fmt: skip
        if self.extra_states:
            assert isinstance(self.aircraft, HasEquilibriumStates)
            controls = dict(zip(self.aircraft.control_names, u.tolist(), strict=True))
            values.update(self.aircraft.equilibrium_states(controls))
        x = np.array([values[name] for name in self.aircraft.state_names], dtype=np.float64)
        return x, u

    def residual(self, z: FloatArray) -> FloatArray:
        rows = [self.state_index[n] for n in (*TRIMMED_STATES, *self.extra_states)]
        try:
            x, u = self.state_and_controls(z)
            xdot = self.aircraft.derivatives(x, u)
        except ArithmeticError:  # a condition beyond the model's arithmetic (vt 1e-300)
            return np.full(len(rows), np.nan)
        return np.asarray(xdot[rows], dtype=np.float64)


def _setup(aircraft: AircraftModel, condition: FlightCondition) -> _Problem:
    names = aircraft.state_names
    missing = [n for n in RIGID_BODY_STATES if n not in names]
    if missing:
        raise ValueError(f"{aircraft.name}: trim needs the rigid-body states, missing {missing}")
    extra = tuple(n for n in names if n not in RIGID_BODY_STATES)
    if extra and not isinstance(aircraft, HasEquilibriumStates):
        raise ValueError(
            f"{aircraft.name}: states {list(extra)} need an equilibrium_states() to be trimmed"
        )
    vt = condition_vt_fps(condition)
    if not (math.isfinite(vt) and vt > 0.0):
        raise AircraftError(f"trim needs a positive airspeed, got vt_fps = {vt}")
    g = aircraft.gravity_fps2 if isinstance(aircraft, HasGravity) else STANDARD_GRAVITY_FPS2
    index = {n: i for i, n in enumerate(names)}
    return _Problem(aircraft, condition, vt, g, index, extra)


def _bounds(aircraft: AircraftModel) -> tuple[FloatArray, FloatArray, tuple[float, float]]:
    """Lower and upper bounds of (alpha_rad, beta_rad, controls...), and the alpha data range.

    Surfaces stay within their position limits; throttle is bounded below by its minimum
    only (trim does not clip it: a pull-up may need more than full throttle).
    """
    ranges = data_ranges(aircraft)
    limits = aircraft.limits if isinstance(aircraft, HasSurfaceLimits) else {}
    alpha_lo, alpha_hi = ranges.get("alpha_deg", DEFAULT_ALPHA_RANGE_DEG)
    beta_lo, beta_hi = ranges.get("beta_deg", (-30.0, 30.0))
    lower = [(alpha_lo - ALPHA_MARGIN_DEG) * RAD_PER_DEG, beta_lo * RAD_PER_DEG]
    upper = [(alpha_hi + ALPHA_MARGIN_DEG) * RAD_PER_DEG, beta_hi * RAD_PER_DEG]
    for name in aircraft.control_names:
        limit = limits.get(name)
        lower.append(-np.inf if limit is None else float(limit.min))
        upper.append(np.inf if limit is None or name == "throttle" else float(limit.max))
    return np.array(lower), np.array(upper), (alpha_lo, alpha_hi)


def _start(alpha_rad: float, lower: FloatArray, upper: FloatArray) -> FloatArray:
    """A starting point: surfaces centred, throttle (the unbounded control) at 0.5."""
    z = np.zeros(len(lower))
    z[0] = alpha_rad
    z[2:] = np.where(np.isfinite(upper[2:]), 0.5 * (lower[2:] + upper[2:]), 0.5)
    return np.clip(z, lower + 1e-9, upper - 1e-9)


def _alpha_guesses_rad(problem: _Problem, lower: FloatArray, upper: FloatArray) -> list[float]:
    """Starting alphas: first the one that best balances the normal force at the start."""
    grid = np.arange(lower[0] + 1e-3, upper[0], 1.0 * RAD_PER_DEG)
    alpha_row = TRIMMED_STATES.index("alpha_rad")
    misfit = [abs(problem.residual(_start(a, lower, upper))[alpha_row]) for a in grid]
    best = float(grid[int(np.argmin(misfit))])
    others = [a * RAD_PER_DEG for a in (2.0, 8.0, 15.0, 25.0, 35.0)]
    return [best, *(a for a in others if lower[0] < a < upper[0] and abs(a - best) > 0.02)]


def trim(
    aircraft: AircraftModel, condition: FlightCondition, *, tolerance: float = DEFAULT_TOLERANCE
) -> TrimPoint:
    """Trim an aircraft at a flight condition (Stevens, Lewis & Johnson 2015, Section 3.6).

    Parameters
    ----------
    aircraft
        The model; the condition's ``xcg`` and ``weight_lb``, when given, reconfigure it.
    condition
        Level flight, a steady coordinated turn (``turn_rate_radps``, positive right) or a
        pull-up (``pull_up_radps``), at gamma = 0. A Mach condition becomes true airspeed
        by the 1976 standard atmosphere at ``alt_ft``.
    tolerance
        Largest accepted residual (the 2-norm of the trimmed derivatives, ft/s², rad/s²).

    Returns
    -------
    TrimPoint
        All states (psi, pn, pe zero), controls, outputs and the residual; ``notes`` flag
        a throttle past full and values beyond the model's data, where it extrapolates.

    Raises
    ------
    TrimError
        When the best solution's residual exceeds ``tolerance``: the condition cannot be
        held with the surfaces inside their limits and alpha within one table cell of
        the data. Also when the trim lies beyond the model's Mach range (``valid_ranges``),
        where its tables are extrapolated. The message gives the condition and the residual.
    """
    model = configured_aircraft(aircraft, condition)
    problem = _setup(model, condition)
    lower, upper, alpha_range = _bounds(model)
    best: tuple[float, FloatArray] | None = None
    for alpha0 in _alpha_guesses_rad(problem, lower, upper):
        try:  # a residual that is no number is judged below, not warned about
            with np.errstate(over="ignore", invalid="ignore"):
                result = least_squares(
                    problem.residual, _start(alpha0, lower, upper), bounds=(lower, upper),
                    method="trf", x_scale="jac", xtol=1e-14, ftol=1e-14, gtol=1e-14,
                    max_nfev=2000,
                )  # fmt: skip
        except ValueError:  # the derivatives are not finite at this start: try the next
            continue
        residual = float(np.linalg.norm(result.fun))
        if not math.isfinite(residual):
            continue
        if best is None or residual < best[0]:
            best = (residual, np.asarray(result.x, dtype=np.float64))
        if residual <= tolerance:
            break
    if best is None:
        raise TrimError(
            f"cannot trim {model.name} in {_describe(condition, problem.vt_fps)}: its "
            "derivatives are not finite from any starting point (a condition beyond the model)"
        )
    residual, z = best
    x, u = problem.state_and_controls(z)
    if residual > tolerance:
        raise TrimError(
            f"cannot trim {model.name} in {_describe(condition, problem.vt_fps)}: residual "
            f"{residual:.3g} exceeds the tolerance {tolerance:g} (best found: alpha "
            f"{z[0] * DEG_PER_RAD:.2f} deg, "
            + ", ".join(f"{n} {v:.4g}" for n, v in zip(model.control_names, u, strict=True))
            + ")"
        )
    outputs = dict(zip(model.output_names, model.outputs(x, u).tolist(), strict=True))
    ranges = data_ranges(model)
    mach_range = ranges.get("mach")
    mach = outputs.get("mach")
    if mach_range is not None and mach is not None and not mach_range[0] <= mach <= mach_range[1]:
        # The tables have no compressibility and the thrust tables end at the range's top:
        # past it the linear extrapolation is no longer data, so refuse.
        raise TrimError(
            f"cannot trim {model.name} in {_describe(condition, problem.vt_fps)}: Mach "
            f"{mach:.3f} is beyond the model's data (Mach {mach_range[0]:g} to "
            f"{mach_range[1]:g}); the solution found (residual {residual:.3g}) would rest on "
            f"extrapolated tables"
        )
    state = dict(zip(model.state_names, x.tolist(), strict=True))
    controls = dict(zip(model.control_names, u.tolist(), strict=True))
    return TrimPoint(
        aircraft=model.name,
        condition=condition,
        state=state,
        controls=controls,
        outputs=outputs,
        residual=residual,
        notes=_notes(condition, problem.vt_fps, state, controls, alpha_range, ranges),
    )


def _describe(condition: FlightCondition, vt_fps: float) -> str:
    speed = f"vt_fps={vt_fps:.6g}" if condition.mach is None else f"mach={condition.mach:g}"
    text = f"{condition.kind} flight at {speed}, alt_ft={condition.alt_ft:g}"
    if condition.kind == "turn":
        text += f", turn_rate_radps={condition.turn_rate_radps:g}"
    elif condition.kind == "pull-up":
        text += f", pull_up_radps={condition.pull_up_radps:g}"
    for name, value in (("xcg", condition.xcg), ("weight_lb", condition.weight_lb)):
        if value is not None:
            text += f", {name}={value:g}"
    return text


def _notes(
    condition: FlightCondition,
    vt_fps: float,
    state: Mapping[str, float],
    controls: Mapping[str, float],
    alpha_range: tuple[float, float],
    ranges: Mapping[str, tuple[float, float]],
) -> tuple[str, ...]:
    notes = []
    if condition.mach is not None:
        notes.append(
            f"vt_fps {vt_fps:.2f} from Mach {condition.mach:g} by the 1976 standard atmosphere"
        )
    if controls.get("throttle", 0.0) > 1.0:
        notes.append(f"throttle {controls['throttle']:.4f} exceeds full throttle (1.0)")
    alpha_deg = state["alpha_rad"] * DEG_PER_RAD
    if not alpha_range[0] <= alpha_deg <= alpha_range[1]:
        notes.append(
            f"alpha {alpha_deg:.2f} deg is beyond the aerodynamic data "
            f"({alpha_range[0]:g} to {alpha_range[1]:g} deg): the tables extrapolate"
        )
    alt_range = ranges.get("alt_ft")
    if alt_range is not None and not alt_range[0] <= condition.alt_ft <= alt_range[1]:
        notes.append(
            f"alt_ft {condition.alt_ft:g} is beyond the model's data ({alt_range[0]:g} to "
            f"{alt_range[1]:g} ft): the thrust tables extrapolate"
        )
    return tuple(notes)
