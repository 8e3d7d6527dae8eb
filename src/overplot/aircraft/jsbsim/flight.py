"""A JSBSim aircraft flying with its own flight-control system, for the simulator.

Where ``JSBSimAircraft`` bypasses the flight-control system to give the bare airframe's
derivatives, this flies the aircraft as JSBSim models it: trimmed by JSBSim's own trim with
the FCS in the loop, then stepped by JSBSim's integrators with the pilot on the normalized
stick and pedal commands, at any frame rate (the integration step is fitted to the frame). It
reports the standard telemetry channels.

Pilot inputs in inches become JSBSim's normalized commands by the travels below (full stick
or pedal = 1). Signs: overplot's ``stick_pitch_in`` is positive aft (nose up) and JSBSim's
elevator command positive nose down, so it is negated; ``stick_roll_in`` positive right rolls
right, as JSBSim's aileron command; ``pedal_in`` positive right yaws nose right, which is
JSBSim's negative rudder command.

The truth of the actuators: given a ``limits`` record (``sim.flight.LimitRecord``), each
integration step at which a surface moved by its rate limit times the step (to
``RATE_TOLERANCE``) is noted from the step's start to its end, and each step's end at which it
sat on a travel limit (to ``STOP_TOLERANCE_DEG``); the limits are the FCS XML's
(``actuators.actuator_limits``).
"""

from __future__ import annotations

import math
from contextlib import suppress
from typing import Protocol

from overplot.aircraft.jsbsim.actuators import actuator_limits
from overplot.aircraft.jsbsim.fdm import new_fdm, quiet
from overplot.aircraft.jsbsim.mapping import (
    OUTPUT_NAMES,
    OUTPUT_PROPERTIES,
    surface_deflections_deg,
    surface_links,
)
from overplot.aircraft.jsbsim.trim import run_level_trim
from overplot.aircraft.model import FlightCondition
from overplot.errors import AircraftError, TrimError
from overplot.lti.card import SurfaceLimits

STICK_PITCH_TRAVEL_IN = 5.0
STICK_ROLL_TRAVEL_IN = 4.0
PEDAL_TRAVEL_IN = 3.0
COMMANDS = {  # pilot control -> (JSBSim command, sign times 1/travel)
    "stick_pitch_in": ("fcs/elevator-cmd-norm", -1.0 / STICK_PITCH_TRAVEL_IN),
    "stick_roll_in": ("fcs/aileron-cmd-norm", 1.0 / STICK_ROLL_TRAVEL_IN),
    "pedal_in": ("fcs/rudder-cmd-norm", -1.0 / PEDAL_TRAVEL_IN),
}
# A step moving by at least (1 - RATE_TOLERANCE) of rate limit x step is on the rate limit:
# JSBSim's kinematic moves by exactly rate x step, up to round-off; a step that reaches its
# target moves less.
RATE_TOLERANCE = 1e-6
STOP_TOLERANCE_DEG = 1e-6


class LimitNotes(Protocol):
    """Where the limits reached are noted (``sim.flight.LimitRecord``)."""

    def note(self, surface: str, kind: str, active: bool, t_s: float) -> None: ...


class JSBSimFlight:
    """A JSBSim aircraft trimmed straight and level at ``condition``, flown frame by frame."""

    def __init__(
        self,
        name: str,
        condition: FlightCondition,
        *,
        dt_s: float = 0.025,
        limits: LimitNotes | None = None,
    ) -> None:
        self.name = name.removeprefix("jsbsim:")
        with quiet():
            fdm = new_fdm(self.name)
        # The frame must be a whole number of integration steps: the aircraft's own step, or
        # the largest below it that divides the frame (25 Hz on a 120 Hz model: 200 Hz).
        own_dt_s = float(fdm.get_delta_t())
        self._steps = math.ceil(dt_s / own_dt_s - 1e-9)
        fdm.set_dt(dt_s / self._steps)
        failure = run_level_trim(fdm, condition)
        if failure:
            raise TrimError(f"jsbsim:{self.name} at {condition}: {failure}")
        self.fdm = fdm
        self.dt_s = dt_s
        self.trim_commands = {cmd: float(fdm[cmd]) for cmd, _ in COMMANDS.values()}
        self.throttle = float(fdm["fcs/throttle-cmd-norm"])
        self._links = surface_links(fdm)
        self.step_s = dt_s / self._steps
        self._step = 0  # integration steps run since the trim
        self.limits = limits
        self.actuators: dict[str, SurfaceLimits] = {}
        if limits is not None:
            with suppress(AircraftError):  # an FCS whose limits are not read: no truth of them
                self.actuators = actuator_limits(self.name)
        self._positions = surface_deflections_deg(fdm, self._links)

    def telemetry_truth(self, pilot: dict[str, float]) -> dict[str, float]:
        """The standard channels now, with the surfaces and the pilot's controls."""
        fdm = self.fdm
        values = {
            name: float(fdm[prop]) * k
            for name, (prop, k) in zip(OUTPUT_NAMES, OUTPUT_PROPERTIES, strict=True)
        }
        values |= surface_deflections_deg(fdm, self._links)
        values["throttle"] = self.throttle
        return {**values, **pilot}

    def advance_frame(self, pilot: dict[str, float]) -> None:
        for control, (command, scale) in COMMANDS.items():
            self.fdm[command] = self.trim_commands[command] + scale * pilot.get(control, 0.0)
        with quiet():
            for _ in range(self._steps):
                self.fdm.run()
                self._note_limits()

    def _note_limits(self) -> None:
        """Note the limits reached in the step just run (JSBSim's own integration step)."""
        start_s = self._step * self.step_s
        self._step += 1
        end_s = self._step * self.step_s  # counted, not summed: no round-off creeps in
        if self.limits is None:
            return
        now = surface_deflections_deg(self.fdm, self._links)
        for surface, limit in self.actuators.items():
            if limit.rate_dps is not None:
                moved = abs(now[surface] - self._positions[surface])
                on_rate = moved >= limit.rate_dps * self.step_s * (1.0 - RATE_TOLERANCE)
                self.limits.note(surface, "rate", on_rate, start_s)
                self.limits.note(surface, "rate", on_rate, end_s)
            on_stop = not (
                limit.min + STOP_TOLERANCE_DEG < now[surface] < limit.max - STOP_TOLERANCE_DEG
            )
            self.limits.note(surface, "position", on_stop, end_s)
        self._positions = now

    @property
    def finite(self) -> bool:
        return math.isfinite(float(self.fdm["velocities/vt-fps"]))
