"""The nonlinear realization of a flight-control system flying its airframe: the 6-DOF
aircraft, the rate- and position-limited actuators, the sensors with their anti-aliasing
filters, and the flight computer, integrated finely enough for the actuator dynamics.

The simulator flies it as "the aircraft"; the engine's nonlinear prediction flies it beside
the linear model. Per frame of the flight computer (``fcs.dt_s``), in this order, and why:

1. Read the true outputs at the frame instant: telemetry samples here, and so do the
   flight-control sensors (after their anti-aliasing filters).
2. The pilot's controls at the frame instant.
3. The flight computer runs its laws on what it sampled; its commands carry its own frame of
   computation delay, and are then held (zero-order hold) for the whole frame.
4. Integrate ``substeps`` fine steps (RK4) of airframe and actuators, the commands arriving
   ``command_delay_s`` late; after each, keep the actuators inside their limits and step the
   sensor filters.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from overplot.aircraft.model import AircraftModel, TrimPoint
from overplot.fcs.computer import SENSED, FlightComputer
from overplot.fcs.description import FlightControlSystem
from overplot.fcs.hardware import actuator_derivative, clamp_actuator
from overplot.fcs.laws import command, sensor_suite
from overplot.lti.discretize import zoh
from overplot.lti.statespace import FloatArray


class ClosedLoopAircraft:
    """An aircraft flown from a trim by its flight-control system.

    Parameters
    ----------
    aircraft
        The nonlinear airframe (states and controls as the F-16's).
    fcs
        Its flight-control system.
    trim_point
        Where the flight starts; actuators, sensors and laws start in equilibrium there.
    substeps
        Fine integration steps per frame; ``command_delay_s`` must be a whole number of them
        (exact or refuse: the delay is not rounded).
    """

    def __init__(
        self,
        aircraft: AircraftModel,
        fcs: FlightControlSystem,
        trim_point: TrimPoint,
        *,
        substeps: int = 10,
    ) -> None:
        self.aircraft = aircraft
        self.fcs = fcs
        self.dt_s = fcs.dt_s
        self.h_s = fcs.dt_s / substeps
        self.substeps = substeps
        delay_steps = fcs.command_delay_s / self.h_s
        if abs(delay_steps - round(delay_steps)) > 1e-9:
            raise ValueError(
                f"command_delay_s {fcs.command_delay_s} is not a whole number of the "
                f"simulator's {self.h_s} s steps; choose substeps to make it one"
            )
        self._delay_steps = round(delay_steps)
        self._states = aircraft.state_names
        self._controls = aircraft.control_names
        self._outputs = aircraft.output_names
        self.surfaces = fcs.surfaces  # the order of actuator_state
        self._actuators = [fcs.actuators[s] for s in self.surfaces]
        self._surface_index = [self._controls.index(s) for s in self.surfaces]

        self.x = np.array([trim_point.state[n] for n in self._states], dtype=np.float64)
        self.u = np.array([trim_point.controls[n] for n in self._controls], dtype=np.float64)
        self.actuator_state = [[trim_point.controls[s], 0.0] for s in self.surfaces]
        trim_commands = [trim_point.controls[s] for s in self.surfaces]
        self._pending: deque[list[float]] = deque(
            [trim_commands] * self._delay_steps, maxlen=self._delay_steps + 1
        )
        self._command = trim_commands

        sensors = sensor_suite(fcs, SENSED)
        self._sensor_inputs = [self._outputs.index(c) for c in sensors.inputs]
        self._sensor_fine = zoh(sensors, self.h_s)
        y0 = self.true_outputs()
        u0 = np.array([y0[c] for c in sensors.inputs])
        # A continuous filter in equilibrium with a constant input: 0 = A x + B u.
        self._sensor_x = np.linalg.solve(sensors.A, -sensors.B @ u0)
        self._sensor_C = sensors.C
        self.computer = FlightComputer(fcs)
        self.computer.initialize(
            sensed={c: y0[c] for c in SENSED},
            surfaces={s: trim_point.controls[s] for s in self.surfaces},
        )
        self.t_s = 0.0

    # -- reading ---------------------------------------------------------------------
    def true_outputs(self) -> dict[str, float]:
        y = self.aircraft.outputs(self.x, self.u)
        return dict(zip(self._outputs, (float(v) for v in y), strict=True))

    def sensed(self) -> dict[str, float]:
        """The flight-control sensors' filtered readings at this instant."""
        values = self._sensor_C @ self._sensor_x
        return dict(zip(SENSED, (float(v) for v in values), strict=True))

    # -- stepping --------------------------------------------------------------------
    def _joint_derivative(self, z: FloatArray, commands: list[float]) -> FloatArray:
        n = len(self._states)
        u = self.u.copy()
        for i, index in enumerate(self._surface_index):
            u[index] = z[n + 2 * i]
        out = np.empty_like(z)
        out[:n] = self.aircraft.derivatives(z[:n], u)
        for i, actuator in enumerate(self._actuators):
            out[n + 2 * i], out[n + 2 * i + 1] = actuator_derivative(
                actuator, float(z[n + 2 * i]), float(z[n + 2 * i + 1]), commands[i]
            )
        return out

    def advance_frame(self, pilot: dict[str, float]) -> None:
        """Steps 2 to 4 of the frame order: the computer's commands, then the fine steps."""
        commands = self.computer.step(pilot, self.sensed())
        held = [commands[command(s)] for s in self.surfaces]
        n, h = len(self._states), self.h_s
        for _ in range(self.substeps):
            self._pending.append(held)
            if len(self._pending) > self._delay_steps:
                self._command = self._pending.popleft()
            y_true = self.aircraft.outputs(self.x, self.u)
            z = np.concatenate([self.x, np.ravel(self.actuator_state)])
            k1 = self._joint_derivative(z, self._command)
            k2 = self._joint_derivative(z + 0.5 * h * k1, self._command)
            k3 = self._joint_derivative(z + 0.5 * h * k2, self._command)
            k4 = self._joint_derivative(z + h * k3, self._command)
            z = z + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            self.x = z[:n]
            for i, actuator in enumerate(self._actuators):
                position, rate = clamp_actuator(
                    actuator, float(z[n + 2 * i]), float(z[n + 2 * i + 1])
                )
                self.actuator_state[i] = [position, rate]
                self.u[self._surface_index[i]] = position
            # The sensor filters see the airframe's output held over the fine step.
            self._sensor_x = (
                self._sensor_fine.A @ self._sensor_x
                + self._sensor_fine.B @ y_true[self._sensor_inputs]
            )
            self.t_s += h
            self.after_fine_step()
        self.t_s = round(self.t_s / self.dt_s) * self.dt_s  # no drift of the frame clock

    def after_fine_step(self) -> None:
        """Called after every fine step (the simulator notes limits for its truth here)."""

    @property
    def finite(self) -> bool:
        return bool(np.all(np.isfinite(self.x))) and math.isfinite(self.t_s)
