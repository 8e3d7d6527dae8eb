"""JSBSim's FDM plumbing: which aircraft ship with it, loading one, keeping it quiet, finding
its properties, and running its models without advancing time.

Nothing here knows overplot's state or control names (``mapping``) or trims (``trim``).
Pitfalls met on the way (the segfault on a second load, the banner, issue #1440):
``docs/jsbsim.md``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

import jsbsim

from overplot.errors import AircraftError

# The aircraft flies over a fixed point, 45 deg N 0 deg E, whatever pn_ft and pe_ft say:
# JSBSim's forces do not depend on a test point's few miles (gravity and the atmosphere vary
# over hundreds), and a fixed point keeps every call at the same gravity and Earth rotation.
REFERENCE_LATITUDE_RAD = math.radians(45.0)
# The ground is put far below the lowest test point: overplot predicts free flight, and
# JSBSim would otherwise add gear contact forces and ground effect near sea level.
TERRAIN_ELEVATION_FT = -10_000.0
# Passes of all models between resetting the engines and their steady state: a system that
# reads another's output sees it one pass late (the c172x's automatic mixture needs two).
SETTLING_PASSES = 3
# At most this many passes to close the alpha-dot loop (see run_frozen); the c172x needs seven
# from a trim perturbed by 3 deg of alpha, models without alpha-dot terms two.
MAX_LOOP_PASSES = 20


class UnknownAircraftError(AircraftError, KeyError):
    """No aircraft of that name ships with JSBSim. Catchable as KeyError or ValueError."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class SilentLogger(jsbsim.FGLogger):
    """Drops every JSBSim log record (file errors, trim reports, mass-balance reports)."""

    def set_level(self, level: jsbsim.LogLevel) -> None: ...
    def file_location(self, filename: str, line: int) -> None: ...
    def message(self, message: str) -> None: ...
    def format(self, format: jsbsim.LogFormat) -> None: ...
    def flush(self) -> None: ...


_SILENT_LOGGER = SilentLogger()
# A handle on the process-wide debug level (a static member). jsbsim 1.3.3 ships stubs, but
# FGJSBBase.__init__ lacks its "-> None" there and its debug_lvl getter claims to return None.
_JSBBASE = jsbsim.FGJSBBase()  # type: ignore[no-untyped-call]


@contextmanager
def quiet() -> Iterator[None]:
    """Silence JSBSim for the duration, then restore the caller's logger and debug level.

    With the process-wide ``debug_lvl`` above zero the FGFDMExec constructor prints a banner
    and run_ic a mass report; the rest goes to a per-thread logger. Both are swapped here, not
    set once, to leave other JSBSim users alone.
    """
    previous_level: int = _JSBBASE.debug_lvl  # type: ignore[assignment]
    previous_logger = jsbsim.get_logger()
    _JSBBASE.debug_lvl = 0
    jsbsim.set_logger(_SILENT_LOGGER)
    try:
        yield
    finally:
        jsbsim.set_logger(previous_logger)
        _JSBBASE.debug_lvl = previous_level


def available_aircraft() -> tuple[str, ...]:
    """The names of the aircraft shipped inside the ``jsbsim`` package, sorted."""
    root = Path(jsbsim.get_default_root_dir()) / "aircraft"
    return tuple(sorted(d.name for d in root.iterdir() if (d / f"{d.name}.xml").is_file()))


def shipped_aircraft(name: str) -> str:
    """The aircraft directory of ``name`` (``"f16"`` or ``"jsbsim:f16"``), checked against
    the shipped ones before JSBSim is asked: loading a missing model into an FGFDMExec that
    already holds one crashes the interpreter."""
    aircraft = name.removeprefix("jsbsim:")
    known = available_aircraft()
    if aircraft not in known:
        raise UnknownAircraftError(
            f"JSBSim ships no aircraft named {aircraft!r}; {len(known)} are available, "
            f"for example {', '.join(known[:8])}"
        )
    return aircraft


def new_fdm(aircraft: str) -> jsbsim.FGFDMExec:
    """An FGFDMExec with ``aircraft`` loaded, engines running, gear up, output off.

    Call it inside ``quiet()``: the constructor prints JSBSim's banner otherwise.
    """
    fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
    try:
        if not fdm.load_model(aircraft):
            raise AircraftError(
                f"JSBSim cannot load the aircraft {aircraft!r} (blank or malformed)"
            )
        fdm.disable_output()  # some aircraft declare CSV files and sockets as outputs
        fdm["ic/terrain-elevation-ft"] = TERRAIN_ELEVATION_FT
        fdm["ic/lat-geod-rad"] = REFERENCE_LATITUDE_RAD
        fdm["ic/long-gc-rad"] = 0.0
        fdm["gear/gear-cmd-norm"] = 0.0
        fdm["propulsion/set-running"] = -1  # -1: every engine
        fdm.run_ic()  # a first pass finds the properties that only FlightGear provides
    except jsbsim.BaseError as error:  # dr1, f104, L17, fokker50 read FlightGear properties
        message = str(error).strip()
        raise AircraftError(
            f"JSBSim cannot fly the aircraft {aircraft!r} alone: {message}"
        ) from None
    return fdm


def property_node(fdm: jsbsim.FGFDMExec, path: str) -> jsbsim.FGPropertyNode:
    """The property ``path`` of a loaded aircraft, as a node (3x cheaper than ``fdm[path]``)."""
    found = fdm.get_property_manager().get_node(path)
    if found is None:
        raise RuntimeError(f"JSBSim aircraft {fdm.get_model_name()!r} has no property {path!r}")
    return found


def run_frozen(
    fdm: jsbsim.FGFDMExec,
    *,
    winds: Sequence[jsbsim.FGPropertyNode],
    accelerations: Sequence[jsbsim.FGPropertyNode],
) -> bool:
    """Run every model at the initial conditions without advancing time; False if JSBSim
    fails.

    In trim mode (actuators, filters and kinematic elements at their steady state) with the
    time step at zero, the engines restarted from a fixed state and brought to their steady
    state, and passes repeated until ``accelerations`` (the body accelerations) are at their
    fixed point to the bit: the result depends on the initial conditions alone, not on the
    previous call. ``winds`` (north, east, down) are zeroed after ``run_ic``.
    """
    with quiet():
        fdm.set_trim_status(True)
        try:
            ok = fdm.run_ic()  # the state, from the initial conditions
            # run_ic also copies the initial conditions' "wind" (airspeed less ground speed:
            # zero, up to a round-off the setters carry from call to call) into the
            # atmosphere. Zeroed here, for the same reason as the setters' order (mapping).
            for wind in winds:
                wind.set_double_value(0.0)
            fdm.suspend_integration()  # dt = 0: run() evaluates without moving the state
            ok = ok and fdm.run()  # the engines' inputs, with the wind at zero
            propulsion = fdm.get_propulsion()
            propulsion.init_running(-1)  # the engines from a fixed start, not the last call
            # init_running also resets engine commands (a piston's mixture) that systems
            # recompute a pass later: passes to settle before the engines' steady state,
            # which uses the inputs of the last pass (JSBSim issue #1440).
            for _ in range(SETTLING_PASSES):
                ok = ok and fdm.run()
            propulsion.get_steady_state()
            # Alpha-dot and beta-dot, which some aerodynamic models read (the c172x's
            # Cm_alphadot), are computed from the body accelerations of the pass before: an
            # algebraic loop that JSBSim's time stepping closes one frame late. Passes repeat
            # until the accelerations are at their fixed point, to the bit, so that none of
            # the previous call's accelerations is left in them.
            previous: list[float] = []
            for _ in range(MAX_LOOP_PASSES):
                ok = ok and fdm.run()
                values = [a.get_double_value() for a in accelerations]
                if values == previous:
                    break
                previous = values
        finally:
            fdm.resume_integration()
            fdm.set_trim_status(False)
    return bool(ok)
