"""Trim by JSBSim's own trim (FGTrim), and linearization by central differences with a step
per variable in its own unit; checked against JSBSim's ``FGLinearization`` in the tests.

Both work through an ``AircraftModel`` (the adapter, ``JSBSimAircraft``), so that a trim is
accepted only if it holds through the adapter's FCS bypass (``docs/jsbsim.md``, "Trim").
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import jsbsim
import numpy as np

from overplot.aircraft.jsbsim.fdm import new_fdm, quiet, shipped_aircraft
from overplot.aircraft.jsbsim.mapping import (
    CONTROL_NAMES,
    OUTPUT_NAMES,
    STATE_NAMES,
    trimmed_controls,
    trimmed_state,
)
from overplot.aircraft.model import AircraftModel, FlightCondition, FloatArray, TrimPoint
from overplot.errors import AircraftError, TrimError
from overplot.lti.statespace import StateSpace

# A JSBSim trim whose derivatives, re-evaluated through the FCS bypass, exceed this norm
# (states' units per second) is refused. JSBSim's own tolerances are 1e-3 ft/s^2 on udot and
# wdot and 1e-4 rad/s^2 on pdot, qdot, rdot; the trims tried come out below 1e-3.
TRIM_RESIDUAL_TOLERANCE = 1e-2
_TRIMMED = [i for i, n in enumerate(STATE_NAMES) if n not in ("pn_ft", "pe_ft")]

# Central-difference steps, one per variable in its own unit: small enough to stay inside a
# cell of JSBSim's aerodynamic tables (alpha breakpoints are degrees apart, Mach 0.1 apart),
# large enough to stay clear of the engine steady-state tolerance (1e-4 lbf of thrust).
STEPS = {
    "vt_fps": 0.1, "alpha_rad": 1e-4, "beta_rad": 1e-4, "phi_rad": 1e-4, "theta_rad": 1e-4,
    "psi_rad": 1e-4, "p_radps": 1e-4, "q_radps": 1e-4, "r_radps": 1e-4, "pn_ft": 10.0,
    "pe_ft": 10.0, "alt_ft": 10.0,
    "throttle": 1e-3, "elevator_deg": 0.01, "aileron_deg": 0.01, "rudder_deg": 0.01,
}  # fmt: skip


def run_level_trim(fdm: jsbsim.FGFDMExec, condition: FlightCondition) -> str:
    """Trim a freshly loaded JSBSim straight and level at ``condition`` (FGTrim, mode tFull:
    all six accelerations to zero at gamma = 0, with the FCS in the loop). Returns why it
    failed, or "" when JSBSim reports success."""
    with quiet():
        fdm["ic/h-sl-ft"] = condition.alt_ft  # before the speed, which Mach depends on
        if condition.mach is not None:
            fdm["ic/mach"] = condition.mach
        elif condition.vt_fps is not None:
            fdm["ic/vt-fps"] = condition.vt_fps
        for key in ("gamma-rad", "beta-rad", "phi-rad", "psi-true-rad", "p-rad_sec",
                    "q-rad_sec", "r-rad_sec"):  # fmt: skip
            fdm[f"ic/{key}"] = 0.0
        fdm["fcs/throttle-cmd-norm"] = 0.5  # where JSBSim's throttle search starts
        try:
            if not fdm.run_ic():
                return "JSBSim could not initialize the condition"
            fdm.do_trim(1)  # 1 = tFull: all six accelerations to zero
        except jsbsim.BaseError as error:  # TrimFailureError and its kin
            return f"JSBSim's trim failed ({error})"
    return ""


def trim_straight_and_level(aircraft: AircraftModel, condition: FlightCondition) -> TrimPoint:
    """``JSBSimAircraft.trim``: JSBSim's trim on a fresh instance, then the surfaces it
    arrives at re-evaluated through ``aircraft`` (the bypass) and refused beyond
    ``TRIM_RESIDUAL_TOLERANCE``; see ``JSBSimAircraft.trim`` for what is raised."""
    if condition.kind != "level":
        raise AircraftError(
            f"{aircraft.name}: the JSBSim adapter trims straight and level only, "
            f"not a {condition.kind}"
        )
    with quiet():
        fdm = new_fdm(shipped_aircraft(aircraft.name))
    mass = f"weight {fdm['inertia/weight-lbs']:.0f} lb, cg x {fdm['inertia/cg-x-in']:.1f} in"
    if condition.weight_lb is not None or condition.xcg is not None:
        raise AircraftError(
            f"{aircraft.name} flies its own mass properties ({mass}); weight_lb="
            f"{condition.weight_lb} and xcg={condition.xcg} cannot be set"
        )
    failure = run_level_trim(fdm, condition)
    x, u = trimmed_state(fdm), trimmed_controls(fdm)
    residual = float(np.linalg.norm(aircraft.derivatives(x, u)[_TRIMMED]))
    if failure or not residual <= TRIM_RESIDUAL_TOLERANCE:
        reason = failure or (
            "the trimmed surfaces do not hold through the FCS bypass "
            f"(tolerance {TRIM_RESIDUAL_TOLERANCE:g})"
        )
        raise TrimError(f"{aircraft.name} at {condition}: {reason}; residual {residual:.3g}")
    return TrimPoint(
        aircraft=aircraft.name,
        condition=condition,
        state=dict(zip(STATE_NAMES, x.tolist(), strict=True)),
        controls=dict(zip(CONTROL_NAMES, u.tolist(), strict=True)),
        outputs=dict(zip(OUTPUT_NAMES, aircraft.outputs(x, u).tolist(), strict=True)),
        residual=residual,
        notes=(
            "trimmed by JSBSim FGTrim (tFull) with the aircraft's FCS in the loop",
            f"the aircraft's own mass properties: {mass}",
            "no engine state: thrust is the engines' steady state at the throttle",
        ),
    )


def linearize_by_steps(
    evaluate: Callable[[FloatArray, FloatArray], FloatArray],
    trim_point: TrimPoint,
    *,
    states: Sequence[str] | None = None,
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
) -> StateSpace:
    """The continuous linear model at a trim by central differences, each variable stepped by
    its own ``STEPS``; ``evaluate(x, u)`` gives the derivatives then the outputs of one
    evaluation. ``states`` drops the others with their coupling (``reduce_states``)."""
    x0 = np.array([trim_point.state[n] for n in STATE_NAMES], dtype=np.float64)
    u0 = np.array([trim_point.controls[n] for n in CONTROL_NAMES], dtype=np.float64)
    columns = []
    for names, moves_x in ((STATE_NAMES, True), (CONTROL_NAMES, False)):
        for i, var in enumerate(names):
            step = np.zeros(len(names))
            step[i] = STEPS[var]
            plus = evaluate(x0 + step, u0) if moves_x else evaluate(x0, u0 + step)
            minus = evaluate(x0 - step, u0) if moves_x else evaluate(x0, u0 - step)
            columns.append((plus - minus) / (2.0 * STEPS[var]))
    n = len(STATE_NAMES)
    jacobian = np.array(columns, dtype=np.float64).T  # rows: xdot then y; columns: x, u
    model = StateSpace(
        jacobian[:n, :n], jacobian[:n, n:], jacobian[n:, :n], jacobian[n:, n:],
        states=STATE_NAMES, inputs=CONTROL_NAMES, outputs=OUTPUT_NAMES,
    )  # fmt: skip
    if states is not None:
        model = model.reduce_states(states)
    return model.select(inputs=inputs, outputs=outputs)
