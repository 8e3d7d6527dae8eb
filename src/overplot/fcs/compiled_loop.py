"""The closed loop of ``fcs.closed_loop`` compiled by numba: the flight computer's two laws
(one block-diagonal discrete system, its stick deadbands), the sensors' fine-step filters,
the rate- and position-limited actuators (``fcs.hardware``'s compiled ``rates`` and
``clamped``), the command delay, the airframe kernel (``aircraft.f16_kernel``) and the RK4
fine steps, in the frame order that module's docstring gives.

Why: the nonlinear prediction costs about 0.8 ms a frame in Python, almost all of it call
overhead (issue 18 asks for 0.1 ms). What keeps the two from drifting apart: nothing here is
a number of its own. ``CompiledClosedLoop`` reads every matrix, index and limit from a
``ClosedLoopAircraft`` built from the one description (its laws, sensor filters, actuators,
delay and starting state), and the tests fly both side by side (tests/fcs).
"""

from __future__ import annotations

import numpy as np

from overplot.aircraft import f16_kernel as kernel
from overplot.aircraft.compiled import compiled
from overplot.aircraft.f16 import _TABLES, F16
from overplot.channels import PILOT_CONTROLS
from overplot.fcs.closed_loop import ClosedLoopAircraft
from overplot.fcs.computer import LATERAL_SURFACES, SENSED
from overplot.fcs.hardware import actuator_numbers, clamped, rates
from overplot.fcs.laws import command, filtered
from overplot.lti.statespace import FloatArray

OUTPUTS = 15  # the kernel's output channels (F16.output_names)


@compiled
def _joint(
    z: FloatArray, u: FloatArray, surface: np.ndarray, act: FloatArray, cmd: FloatArray,
    scalars: FloatArray, axes: FloatArray, a2: FloatArray, a1: FloatArray, th: FloatArray,
) -> FloatArray:  # fmt: skip
    # d/dt of [airframe; actuator positions and rates], the actuators driving the controls
    uu = u.copy()
    for i in range(surface.size):
        uu[surface[i]] = z[13 + 2 * i]
    out = np.empty_like(z)
    out[:13] = kernel.derivatives(z[:13], uu, scalars, axes, a2, a1, th)
    for i in range(surface.size):
        out[13 + 2 * i], out[14 + 2 * i] = rates(
            act[i, 0], act[i, 1], act[i, 2], act[i, 3], act[i, 4],
            z[13 + 2 * i], z[14 + 2 * i], cmd[i],
        )  # fmt: skip
    return out


@compiled
def fly_frames(
    pilot: FloatArray, x: FloatArray, u: FloatArray, actuators: FloatArray,
    pending: FloatArray, head: np.ndarray, held_now: FloatArray, sensor_x: FloatArray,
    law_z: FloatArray, law_system: FloatArray, law_inputs: np.ndarray,
    deadband_at: np.ndarray, deadband_width: FloatArray, command_of: np.ndarray,
    surface: np.ndarray, act: FloatArray, sensor_a: FloatArray, sensor_b: FloatArray,
    sensor_c: FloatArray, sensor_inputs: np.ndarray, substeps: int, h: float,
    scalars: FloatArray, axes: FloatArray, a2: FloatArray, a1: FloatArray, th: FloatArray,
    out: FloatArray,
) -> None:  # fmt: skip
    """Fly ``pilot`` (frames by ``PILOT_CONTROLS``), the state arrays updated in place;
    ``out[k]``: the kernel's outputs and the actuator positions at frame ``k``'s instant."""
    n_law = law_z.size - law_inputs.size
    n_act = surface.size
    delay = pending.shape[0]
    v = np.empty(pilot.shape[1] + sensor_c.shape[0])
    for k in range(pilot.shape[0]):
        y = kernel.outputs(x, u, scalars, axes, a2, a1, th)
        out[k, :OUTPUTS] = y
        for i in range(n_act):
            out[k, OUTPUTS + i] = actuators[2 * i]
        # the computer: pilot and filtered sensors in, surface commands out
        v[: pilot.shape[1]] = pilot[k]
        v[pilot.shape[1] :] = sensor_c @ sensor_x
        for j in range(law_inputs.size):
            law_z[n_law + j] = v[law_inputs[j]]
        for j in range(deadband_at.size):
            value, w = law_z[n_law + deadband_at[j]], deadband_width[j]
            law_z[n_law + deadband_at[j]] = (
                value - w if value > w else (value + w if value < -w else 0.0)
            )
        w_out = law_system @ law_z
        law_z[:n_law] = w_out[:n_law]
        held = np.empty(n_act)
        for i in range(n_act):
            held[i] = w_out[n_law + command_of[i]]
        for _ in range(substeps):
            if delay == 0:
                held_now[:] = held
            else:  # the oldest command of the delay line goes out, the new one in
                held_now[:] = pending[head[0]]
                pending[head[0]] = held
                head[0] = (head[0] + 1) % delay
            y_true = kernel.outputs(x, u, scalars, axes, a2, a1, th)
            z = np.concatenate((x, actuators))
            k1 = _joint(z, u, surface, act, held_now, scalars, axes, a2, a1, th)
            k2 = _joint(z + 0.5 * h * k1, u, surface, act, held_now, scalars, axes, a2, a1, th)
            k3 = _joint(z + 0.5 * h * k2, u, surface, act, held_now, scalars, axes, a2, a1, th)
            k4 = _joint(z + h * k3, u, surface, act, held_now, scalars, axes, a2, a1, th)
            z = z + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            x[:] = z[:13]
            for i in range(n_act):
                position, rate = clamped(
                    act[i, 2], act[i, 3], act[i, 4], z[13 + 2 * i], z[14 + 2 * i]
                )
                actuators[2 * i], actuators[2 * i + 1] = position, rate
                u[surface[i]] = position
            sensor_x[:] = sensor_a @ sensor_x + sensor_b @ y_true[sensor_inputs]


def compilable(loop: ClosedLoopAircraft) -> bool:
    """Whether ``loop``'s airframe is the F-16 kernel's (the demo, x29like): others (JSBSim)
    fly in Python only."""
    return compilable_airframe(loop.aircraft)


def compilable_airframe(aircraft: object) -> bool:
    """``compilable`` of a closed loop around ``aircraft``."""
    return isinstance(aircraft, F16)


class CompiledClosedLoop:
    """``loop`` flown by ``fly_frames`` from its present state (``loop`` itself is left as
    it was: its arrays are copied)."""

    def __init__(self, loop: ClosedLoopAircraft) -> None:
        if not compilable(loop):
            raise TypeError(f"{loop.aircraft.name} is not flown by the F-16 kernel")
        aircraft = loop.aircraft
        assert isinstance(aircraft, F16)
        computer = loop.computer
        pitch, lateral = computer.pitch_law, computer.lateral_law
        n_p, n_l = pitch.order, lateral.order
        m_p, m_l = len(pitch.inputs), len(lateral.inputs)
        o_p, o_l = len(pitch.outputs), len(lateral.outputs)
        # the two laws as one block-diagonal system on [x_pitch; x_lateral; u_pitch; u_lateral]
        system = np.zeros((n_p + n_l + o_p + o_l, n_p + n_l + m_p + m_l))
        xs, us = slice(0, n_p), slice(n_p + n_l, n_p + n_l + m_p)
        xl, ul = slice(n_p, n_p + n_l), slice(n_p + n_l + m_p, n_p + n_l + m_p + m_l)
        yp, yl = slice(n_p + n_l, n_p + n_l + o_p), slice(n_p + n_l + o_p, None)
        system[xs, xs], system[xs, us], system[yp, xs], system[yp, us] = (
            pitch.A, pitch.B, pitch.C, pitch.D,
        )  # fmt: skip
        system[xl, xl], system[xl, ul], system[yl, xl], system[yl, ul] = (
            lateral.A, lateral.B, lateral.C, lateral.D,
        )  # fmt: skip
        self._law_system = np.ascontiguousarray(system)
        self._law_z = np.concatenate(
            [computer._pitch.state, computer._lateral.state, np.zeros(m_p + m_l)]
        )
        names = [*PILOT_CONTROLS, *(filtered(s) for s in SENSED)]
        law_inputs = [*pitch.inputs, *lateral.inputs]
        self._law_inputs = np.array([names.index(n) for n in law_inputs], dtype=np.int64)
        fcs = loop.fcs
        deadbands = {
            "stick_pitch_in": fcs.pitch.stick_deadband_in,
            "stick_roll_in": fcs.lateral.stick_deadband_in,
        }
        at = [pitch.input_index("stick_pitch_in"), m_p + lateral.input_index("stick_roll_in")]
        self._deadband_at = np.array(at, dtype=np.int64)
        self._deadband_width = np.array(list(deadbands.values()), dtype=np.float64)
        commands = [command(s) for s in (*fcs.pitch_surfaces, *LATERAL_SURFACES)]
        self._command_of = np.array(
            [commands.index(command(s)) for s in loop.surfaces], dtype=np.int64
        )
        self._surface = np.array(loop._surface_index, dtype=np.int64)
        self._act = np.array([actuator_numbers(a) for a in loop._actuators], dtype=np.float64)
        self._sensor_a = np.ascontiguousarray(loop._sensor_fine.A)
        self._sensor_b = np.ascontiguousarray(loop._sensor_fine.B)
        self._sensor_c = np.ascontiguousarray(loop._sensor_C)
        self._sensor_inputs = np.array(loop._sensor_inputs, dtype=np.int64)
        self._substeps, self._h_s = loop.substeps, loop.h_s
        self._airframe = (aircraft._scalars, *_TABLES)
        # the state, copied
        self.x = loop.x.copy()
        self.u = loop.u.copy()
        self.actuators = np.ravel(np.array(loop.actuator_state, dtype=np.float64))
        self._sensor_x = loop._sensor_x.copy()
        pending = list(loop._pending)
        self._pending = np.array(pending, dtype=np.float64).reshape(len(pending), len(self._act))
        self._head = np.zeros(1, dtype=np.int64)
        self._held_now = np.array(loop._command, dtype=np.float64)
        self.surfaces = loop.surfaces
        self.output_names = aircraft.output_names

    def fly(self, pilot: FloatArray) -> FloatArray:
        """Fly the frames of ``pilot`` (frames by ``PILOT_CONTROLS``, perturbations as the
        Python loop takes them): per frame, the outputs and the surfaces' positions at its
        instant (``output_names``, then ``surfaces``), read before it is flown."""
        p = np.ascontiguousarray(pilot, dtype=np.float64).reshape(-1, len(PILOT_CONTROLS))
        out = np.empty((p.shape[0], OUTPUTS + len(self.surfaces)))
        fly_frames(
            p, self.x, self.u, self.actuators, self._pending, self._head, self._held_now,
            self._sensor_x, self._law_z, self._law_system, self._law_inputs,
            self._deadband_at, self._deadband_width, self._command_of, self._surface,
            self._act, self._sensor_a, self._sensor_b, self._sensor_c, self._sensor_inputs,
            self._substeps, self._h_s, *self._airframe, out,
        )  # fmt: skip
        return out
