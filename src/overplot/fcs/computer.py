"""The flight computer: the nonlinear discrete realization of the control laws.

It steps exactly the discrete systems that the linear model builder augments (``fcs.laws``),
with the stick deadbands active in front of them. The surface limits are in the actuators
(``fcs.hardware``), as on the aircraft.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from overplot.channels import PILOT_CONTROLS
from overplot.errors import TrimError
from overplot.fcs.description import FlightControlSystem
from overplot.fcs.laws import (
    LATERAL_SENSED,
    PITCH_SENSED,
    command,
    filtered,
    lateral_law,
    pitch_law,
)
from overplot.lti.simulate import Stepper
from overplot.lti.statespace import FloatArray, StateSpace

SENSED = (*PITCH_SENSED, *LATERAL_SENSED)
LATERAL_SURFACES = ("aileron_deg", "rudder_deg")


def equilibrium_state(law: StateSpace, u: FloatArray, y: FloatArray) -> FloatArray:
    """The state at which a discrete law, fed the constant input ``u``, stays put and gives
    the output ``y``: ``x = A x + B u`` and ``y = C x + D u`` (its integrators hold the trim).

    Raises ``TrimError`` with the residual when no such state exists.
    """
    n = law.order
    lhs = np.vstack([np.eye(n) - law.A, law.C])
    rhs = np.concatenate([law.B @ u, y - law.D @ u])
    x, *_ = np.linalg.lstsq(lhs, rhs, rcond=None)
    residual = float(np.linalg.norm(lhs @ x - rhs))
    if residual > 1e-9 * max(1.0, float(np.linalg.norm(rhs))):
        raise TrimError(
            f"the control law has no equilibrium at this trim (residual {residual:.3g})"
        )
    return np.asarray(x, dtype=np.float64)


class FlightComputer:
    """Steps the pitch and lateral-directional laws once per frame (``fcs.dt_s``).

    Inputs per frame: the pilot's controls (inches, as telemetered, before the deadband) and
    the filtered sensor signals (``q_filtered_dps``, ...). Output: the surface commands, in
    degrees, already one computation frame late (the law's own unit delay): each pitch
    effector's, then the aileron's and the rudder's.
    """

    def __init__(self, fcs: FlightControlSystem) -> None:
        self.fcs = fcs
        self.pitch_law = pitch_law(fcs)
        self.lateral_law = lateral_law(fcs)
        self._pitch = Stepper(
            self.pitch_law, deadbands={"stick_pitch_in": fcs.pitch.stick_deadband_in}
        )
        self._lateral = Stepper(
            self.lateral_law, deadbands={"stick_roll_in": fcs.lateral.stick_deadband_in}
        )
        self._pitch_u = np.zeros(len(self.pitch_law.inputs))
        self._lateral_u = np.zeros(len(self.lateral_law.inputs))

    def _inputs(self, law: StateSpace, values: Mapping[str, float]) -> FloatArray:
        return np.array([values[name] for name in law.inputs], dtype=np.float64)

    def initialize(self, *, sensed: Mapping[str, float], surfaces: Mapping[str, float]) -> None:
        """Start from the trim: pilot controls at zero, the laws' states at the equilibrium
        that commands the trimmed surfaces from the trimmed sensor readings."""
        values = {
            **dict.fromkeys(PILOT_CONTROLS, 0.0),
            **{filtered(k): v for k, v in sensed.items()},
        }
        for law, stepper, targets in (
            (self.pitch_law, self._pitch, self.fcs.pitch_surfaces),
            (self.lateral_law, self._lateral, LATERAL_SURFACES),
        ):
            u = self._inputs(law, values)
            y = np.array([surfaces[t] for t in targets], dtype=np.float64)
            stepper.reset(equilibrium_state(law, u, y))

    def step(self, pilot: Mapping[str, float], sensed: Mapping[str, float]) -> dict[str, float]:
        """One frame: the surface commands (deg) for these pilot inputs and sensor readings."""
        values = {**pilot, **{filtered(k): v for k, v in sensed.items()}}
        pitch = self._pitch.step(self._inputs(self.pitch_law, values))
        lateral = self._lateral.step(self._inputs(self.lateral_law, values))
        surfaces = (*self.fcs.pitch_surfaces, *LATERAL_SURFACES)
        return {command(s): float(v) for s, v in zip(surfaces, (*pitch, *lateral), strict=True)}
