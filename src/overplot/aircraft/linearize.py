"""Linearization about a trim by numerical differentiation that respects the tables' cells.

The F-16's tables are piecewise linear: in alpha (5 deg cells), beta (5 and 10 deg), elevator
(12 deg), and its engine switches branches at 50 % power and throttle 0.77. A difference that
straddles such a breakpoint mixes two slopes. So each variable gets a step scaled to its
magnitude and unit (``max(1e-5 |x|, floor)``, the floor set by the unit suffix), and

- where ``[x - h, x + h]`` stays inside one cell: the central difference
  ``(f(x + h) - f(x - h)) / 2h``;
- where ``x`` lies within a step of a breakpoint: the second-order one-sided difference on
  the side that stays in the cell (the side with more room; forward when ``x`` sits on the
  breakpoint itself, giving the slope of the cell above):
  ``(-3 f(x) + 4 f(x + h) - f(x + 2h)) / 2h``, its mirror backward, with ``2h`` inside the
  cell.

The breakpoints come from the aircraft's ``breakpoints(x, u)`` when it has one; otherwise
every difference is central. Steps scaled per variable are what SIDPAC's ``lnze`` (E. A.
Morelli, NASA Langley) does; python-control's ``linearize`` uses one fixed forward step.

The model is the perturbation model about the trim: ``d(dx)/dt = A dx + B du``,
``dy = C dx + D du``. Derivatives that are not zero at the trim (heading rate in a turn,
pitch rate in a pull-up, the position rates) are not part of it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from overplot.aircraft.model import AircraftModel, FloatArray, HasBreakpoints, TrimPoint
from overplot.aircraft.trim import configured_aircraft
from overplot.errors import UnknownNameError
from overplot.lti.statespace import StateSpace

LONGITUDINAL_STATES = ("vt_fps", "alpha_rad", "theta_rad", "q_radps")
LONGITUDINAL_STATES_WITH_ENGINE = (*LONGITUDINAL_STATES, "pow_pct")
LATERAL_STATES = ("beta_rad", "phi_rad", "p_radps", "r_radps")
LONGITUDINAL_INPUTS = ("throttle", "elevator_deg")
LATERAL_INPUTS = ("aileron_deg", "rudder_deg")
LONGITUDINAL_OUTPUTS = (
    "vt_fps", "alpha_deg", "theta_deg", "q_dps", "nz_g", "nz_sensor_g", "mach", "qbar_psf",
)  # fmt: skip
LATERAL_OUTPUTS = ("beta_deg", "phi_deg", "p_dps", "r_dps", "ny_g", "ny_sensor_g")

RELATIVE_STEP = 1e-5
"""The step relative to a variable's magnitude, about the cube root of machine epsilon
(where a central difference's truncation and rounding errors balance)."""

STEP_FLOOR = {
    "rad": 1e-5, "radps": 1e-5, "deg": 1e-3, "dps": 1e-3, "fps": 1e-3, "ft": 0.1,
    "pct": 1e-3, "g": 1e-5,
}  # fmt: skip
"""The smallest step per unit suffix (a variable at zero still needs a step); 1e-5 for
dimensionless variables (throttle) and unknown suffixes."""

DEFAULT_FLOOR = 1e-5


def nominal_step(name: str, value: float) -> float:
    """The differentiation step for variable ``name`` at ``value``: ``max(1e-5 |value|,
    floor)`` with the floor of the name's unit suffix (``STEP_FLOOR``)."""
    suffix = name.rpartition("_")[2]
    floor = STEP_FLOOR.get(suffix, DEFAULT_FLOOR)
    return max(RELATIVE_STEP * abs(value), floor)


def difference_plan(value: float, step: float, kinks: Sequence[float]) -> tuple[float, int]:
    """The step and direction that keep a difference inside one cell.

    Returns ``(h, direction)``: direction 0 is central over ``[value - h, value + h]``,
    +1 forward over ``[value, value + 2h]``, -1 backward over ``[value - 2h, value]``.
    A value within ``1e-9 step`` of a kink counts as on it (then forward).
    """
    tie = 1e-9 * step
    on_kink = any(abs(k - value) <= tie for k in kinks)
    below = max((k for k in kinks if k < value - tie), default=-math.inf)
    above = min((k for k in kinks if k > value + tie), default=math.inf)
    if on_kink:
        return min(step, 0.5 * (above - value)), 1
    if value - step >= below and value + step <= above:
        return step, 0
    room_up, room_down = above - value, value - below
    if room_up >= room_down:
        return min(step, 0.5 * room_up), 1
    return min(step, 0.5 * room_down), -1


def _derivative(
    f: Callable[[float], FloatArray], value: float, plan: tuple[float, int]
) -> FloatArray:
    h, direction = plan
    if direction == 0:
        return (f(value + h) - f(value - h)) / (2.0 * h)
    s = float(direction)
    return s * (-3.0 * f(value) + 4.0 * f(value + s * h) - f(value + 2.0 * s * h)) / (2.0 * h)


def selected(kind: str, requested: Sequence[str] | None, known: tuple[str, ...]) -> tuple[str, ...]:
    """The names of a linearization's subset of ``kind`` (state, input, output): all
    ``known`` when none are asked for.

    Raises
    ------
    UnknownNameError
        Naming those asked for that the model does not have, and those it has.
    """
    if requested is None:
        return known
    names = tuple(requested)
    unknown = [n for n in names if n not in known]
    if unknown:
        raise UnknownNameError(
            f"no {kind} named {', '.join(unknown)}; the {kind}s are {', '.join(known)}"
        )
    if not names:
        raise UnknownNameError(f"no {kind} asked for; the {kind}s are {', '.join(known)}")
    return names


def linearize(
    aircraft: AircraftModel,
    trim_point: TrimPoint,
    *,
    states: Sequence[str] | None = None,
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
    step_scale: float = 1.0,
) -> StateSpace:
    """The continuous linear model of an aircraft about a trim, by cell-aware differences.

    Parameters
    ----------
    aircraft
        The model that was trimmed (the trim's ``xcg`` and ``weight_lb`` reconfigure it).
    trim_point
        The trim (``trim_point.aircraft`` must be ``aircraft.name``).
    states, inputs, outputs
        Subsets by name, in the order wanted (all by default). States left out are held at
        their trim values: their coupling is dropped.
    step_scale
        Multiplies every step (for checks that a result does not depend on the step).

    Returns
    -------
    StateSpace
        Continuous time, with the named rows and columns; ``A`` and ``B`` in the states'
        units per second per unit of the state or input, ``C`` and ``D`` in output units.

    References
    ----------
    Stevens, Lewis & Johnson (2015), Section 3.7 (numerical linearization); SIDPAC ``lnze``
    (steps scaled per variable). See the module docstring for the rule.
    """
    if trim_point.aircraft != aircraft.name:
        raise ValueError(f"the trim is of {trim_point.aircraft!r}, the aircraft {aircraft.name!r}")
    if not (math.isfinite(step_scale) and step_scale > 0):
        raise ValueError(f"step_scale must be a positive number, got {step_scale}")
    model = configured_aircraft(aircraft, trim_point.condition)
    state_names = selected("state", states, model.state_names)
    input_names = selected("input", inputs, model.control_names)
    output_names = selected("output", outputs, model.output_names)
    try:
        x0 = np.array([trim_point.state[n] for n in model.state_names], dtype=np.float64)
        u0 = np.array([trim_point.controls[n] for n in model.control_names], dtype=np.float64)
    except KeyError as missing:
        raise ValueError(f"the trim point has no value for {missing}") from None
    rows = [model.state_names.index(n) for n in state_names]
    out_rows = [model.output_names.index(n) for n in output_names]
    kinks: Mapping[str, Sequence[float]] = (
        model.breakpoints(x0, u0) if isinstance(model, HasBreakpoints) else {}
    )

    def response(x: FloatArray, u: FloatArray) -> FloatArray:
        return np.concatenate(
            [model.derivatives(x, u)[rows], model.outputs(x, u)[out_rows]]
        ).astype(np.float64)

    def column(name: str, base: FloatArray, index: int, is_state: bool) -> FloatArray:
        def f(value: float) -> FloatArray:
            moved = base.copy()
            moved[index] = value
            return response(moved, u0) if is_state else response(x0, moved)

        value = float(base[index])
        plan = difference_plan(value, step_scale * nominal_step(name, value), kinks.get(name, ()))
        return _derivative(f, value, plan)

    n = len(state_names)
    state_cols = [column(s, x0, model.state_names.index(s), True) for s in state_names]
    input_cols = [column(c, u0, model.control_names.index(c), False) for c in input_names]
    dx = np.array(state_cols).T.reshape(n + len(out_rows), n)
    du = np.array(input_cols).T.reshape(n + len(out_rows), len(input_names))
    return StateSpace(
        dx[:n], du[:n], dx[n:], du[n:],
        states=state_names, inputs=input_names, outputs=output_names,
    )  # fmt: skip


def _present(names: Sequence[str], known: tuple[str, ...]) -> tuple[str, ...]:
    return tuple(n for n in names if n in known)


def linearize_longitudinal(
    aircraft: AircraftModel,
    trim_point: TrimPoint,
    *,
    engine: bool = True,
    outputs: Sequence[str] | None = None,
) -> StateSpace:
    """The longitudinal model: states ``vt_fps, alpha_rad, theta_rad, q_radps`` (with
    ``pow_pct`` when ``engine``), inputs ``throttle`` (only with the engine state: thrust
    follows the power state, not the throttle) and ``elevator_deg``, the longitudinal
    channels of ``LONGITUDINAL_OUTPUTS`` by default. Exact decoupling needs a symmetric
    trim (level or pull-up); in a turn the neglected coupling is not zero."""
    states = LONGITUDINAL_STATES_WITH_ENGINE if engine else LONGITUDINAL_STATES
    inputs = LONGITUDINAL_INPUTS if engine else ("elevator_deg",)
    return linearize(
        aircraft,
        trim_point,
        states=_present(states, aircraft.state_names),
        inputs=_present(inputs, aircraft.control_names),
        outputs=_present(LONGITUDINAL_OUTPUTS, aircraft.output_names)
        if outputs is None
        else outputs,
    )


def linearize_lateral(
    aircraft: AircraftModel, trim_point: TrimPoint, *, outputs: Sequence[str] | None = None
) -> StateSpace:
    """The lateral-directional model: states ``beta_rad, phi_rad, p_radps, r_radps``, inputs
    ``aileron_deg, rudder_deg``, the channels of ``LATERAL_OUTPUTS`` by default."""
    return linearize(
        aircraft,
        trim_point,
        states=_present(LATERAL_STATES, aircraft.state_names),
        inputs=_present(LATERAL_INPUTS, aircraft.control_names),
        outputs=_present(LATERAL_OUTPUTS, aircraft.output_names) if outputs is None else outputs,
    )
