"""A JSBSim aircraft flying with its own flight-control system, for the simulator.

Where ``JSBSimAircraft`` bypasses the flight-control system to give the bare airframe's
derivatives, this flies the aircraft as JSBSim models it: trimmed by JSBSim's own trim with
the FCS in the loop, then stepped by JSBSim's integrators with the pilot on the normalized
stick and pedal commands. It reports the standard telemetry channels.

Pilot inputs in inches become JSBSim's normalized commands by the travels below (full stick
or pedal = 1). Signs: overplot's ``stick_pitch_in`` is positive aft (nose up) and JSBSim's
elevator command positive nose down, so it is negated; ``stick_roll_in`` positive right rolls
right, as JSBSim's aileron command; ``pedal_in`` positive right yaws nose right, which is
JSBSim's negative rudder command.
"""

from __future__ import annotations

import math

import jsbsim

from overplot.aircraft.jsbsim.adapter import (
    _OUTPUT_PROPERTIES,
    OUTPUT_NAMES,
    _new_fdm,
    _quiet,
    _surface_links,
)
from overplot.aircraft.model import FlightCondition
from overplot.errors import TrimError

STICK_PITCH_TRAVEL_IN = 5.0
STICK_ROLL_TRAVEL_IN = 4.0
PEDAL_TRAVEL_IN = 3.0
COMMANDS = {  # pilot control -> (JSBSim command, sign times 1/travel)
    "stick_pitch_in": ("fcs/elevator-cmd-norm", -1.0 / STICK_PITCH_TRAVEL_IN),
    "stick_roll_in": ("fcs/aileron-cmd-norm", 1.0 / STICK_ROLL_TRAVEL_IN),
    "pedal_in": ("fcs/rudder-cmd-norm", -1.0 / PEDAL_TRAVEL_IN),
}


class JSBSimFlight:
    """A JSBSim aircraft trimmed straight and level at ``condition``, flown frame by frame."""

    def __init__(self, name: str, condition: FlightCondition, *, dt_s: float = 0.025) -> None:
        self.name = name.removeprefix("jsbsim:")
        with _quiet():
            fdm = _new_fdm(self.name)
            fdm["ic/h-sl-ft"] = condition.alt_ft
            if condition.mach is not None:
                fdm["ic/mach"] = condition.mach
            elif condition.vt_fps is not None:
                fdm["ic/vt-fps"] = condition.vt_fps
            for key in ("gamma-rad", "beta-rad", "phi-rad", "p-rad_sec", "q-rad_sec", "r-rad_sec"):
                fdm[f"ic/{key}"] = 0.0
            fdm["fcs/throttle-cmd-norm"] = 0.5
            try:
                fdm.run_ic()
                fdm.do_trim(1)
            except jsbsim.BaseError as error:
                raise TrimError(
                    f"jsbsim:{self.name} at {condition}: JSBSim's trim failed ({error})"
                ) from None
        self.fdm = fdm
        self.trim_commands = {cmd: float(fdm[cmd]) for cmd, _ in COMMANDS.values()}
        self.throttle = float(fdm["fcs/throttle-cmd-norm"])
        steps = dt_s / fdm.get_delta_t()
        if abs(steps - round(steps)) > 1e-6:
            raise ValueError(
                f"the frame {dt_s} s is not a whole number of JSBSim's {fdm.get_delta_t()} s steps"
            )
        self._steps = round(steps)
        self._links = _surface_links(fdm)

    def telemetry_truth(self, pilot: dict[str, float]) -> dict[str, float]:
        """The standard channels now, with the surfaces and the pilot's controls."""
        fdm = self.fdm
        values = {
            name: float(fdm[prop]) * k
            for name, (prop, k) in zip(OUTPUT_NAMES, _OUTPUT_PROPERTIES, strict=True)
        }
        for control, links in self._links.items():
            fit = sum(link.gain * fdm[link.prop] for link in links)
            values[control] = math.degrees(fit / sum(link.gain**2 for link in links))
        values["throttle"] = self.throttle
        return {**values, **pilot}

    def advance_frame(self, pilot: dict[str, float]) -> None:
        for control, (command, scale) in COMMANDS.items():
            self.fdm[command] = self.trim_commands[command] + scale * pilot.get(control, 0.0)
        with _quiet():
            for _ in range(self._steps):
                self.fdm.run()

    @property
    def finite(self) -> bool:
        return math.isfinite(float(self.fdm["velocities/vt-fps"]))
