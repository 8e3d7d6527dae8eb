"""Flying a script: trim at the script's test point (or any condition asked for), then frame
after frame at the frame rate asked for, paced in real time or as fast as possible, handing each
telemetry frame on and recording the truth."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from typing import Any, Protocol

from overplot.aircraft.atmosphere import mach_to_vt_fps
from overplot.aircraft.jsbsim.flight import JSBSimFlight
from overplot.aircraft.model import FlightCondition
from overplot.aircraft.registry import make_aircraft, trim_aircraft
from overplot.aircraft.transonic import TransonicLaw
from overplot.errors import AircraftError
from overplot.fcs.demo import flight_control_system
from overplot.sim.flight import (
    TELEMETRY_CHANNELS,
    FlightSimulator,
    LimitRecord,
    telemetry_channels,
)
from overplot.sim.measurement import Instrumentation
from overplot.sim.pilot import Pilot, Script

FrameSink = Callable[[float, dict[str, float]], None]

DEFAULT_RATE_HZ = 40.0
"""The telemetry's frame rate when none is asked for (the demo's flight computer's)."""


def frame_period_s(aircraft: str, rate_hz: float | None = None) -> float:
    """The simulator's frame, s, for ``aircraft`` at ``rate_hz`` (None: its own rate).

    A JSBSim aircraft flies at any rate (its integration step is fitted to the frame); a
    built-in aircraft's flight-control system runs at its own frame, and another rate is an
    ``AircraftError``.
    """
    if aircraft.startswith("jsbsim:"):
        return 1.0 / (rate_hz or DEFAULT_RATE_HZ)
    dt_s = flight_control_system(aircraft).dt_s
    if rate_hz is not None and abs(rate_hz * dt_s - 1.0) > 1e-9:
        raise AircraftError(
            f"{aircraft} flies at its flight-control system's frame, {1.0 / dt_s:g} Hz, not "
            f"{rate_hz:g} Hz (another rate needs a jsbsim: aircraft)"
        )
    return dt_s


def aircraft_channels(aircraft: str) -> tuple[str, ...]:
    """The telemetry channels of ``aircraft`` as the simulator flies it: a built-in aircraft's
    surfaces are its flight-control system's, a JSBSim aircraft's the primary three."""
    if aircraft.startswith("jsbsim:"):
        return TELEMETRY_CHANNELS
    return telemetry_channels(flight_control_system(aircraft).surfaces)


def level_condition(plan: Script, condition: FlightCondition | None) -> FlightCondition:
    """The condition to fly ``plan`` at: ``condition`` (a Mach number made a true airspeed by
    the 1976 standard atmosphere, so that every aircraft trims at the same speed), or the
    script's own."""
    if condition is None:
        return FlightCondition(alt_ft=plan.alt_ft, vt_fps=plan.vt_fps)
    if condition.vt_fps is not None:
        return condition
    assert condition.mach is not None  # FlightCondition guarantees one of the two
    return replace(condition, vt_fps=mach_to_vt_fps(condition.mach, condition.alt_ft), mach=None)


class PilotControls(Protocol):
    """Who moves the controls: ``pilot.Pilot`` (a script), ``recorded_pilot.RecordedPilot``."""

    def controls(self, t_s: float) -> dict[str, float]: ...


@dataclass
class Flight:
    """What a simulator run leaves: the telemetry frames and the truth beside them."""

    channels: tuple[str, ...]
    frames: list[tuple[float, dict[str, float]]] = field(default_factory=list)
    truth: dict[str, Any] = field(default_factory=dict)


def _truth(
    plan: Script,
    aircraft: str,
    condition: dict[str, float],
    trim: dict[str, Any],
    limits: dict[tuple[str, str], list[list[float]]],
    instruments: Instrumentation,
    seed: int,
) -> dict[str, Any]:
    return {
        "format": "overplot-sim-truth",
        "version": 1,
        "aircraft": aircraft,
        "script": plan.name,
        "seed": seed,
        "instrumentation": instruments.enabled,
        "condition": condition,
        "trim": trim,
        "maneuvers": [
            {
                "kind": i.kind,
                "control": i.control,
                "t_start": i.start_s,
                "t_end": i.end_s,
                "amplitude_in": i.amplitude_in,
            }
            for i in plan.inputs
        ],
        "limits": [
            {"surface": surface, "kind": kind, "t_start": t0, "t_end": t1}
            for (surface, kind), spans in sorted(limits.items())
            for t0, t1 in spans
        ],
        "spikes": [{"t": t, "channel": c} for t, c in instruments.spikes],
    }


def fly(
    plan: Script,
    *,
    aircraft: str = "demo",
    seed: int = 0,
    instrumented: bool = True,
    realtime: bool = False,
    speed: float = 1.0,
    on_frame: FrameSink | None = None,
    t_offset_s: float = 0.0,
    stop: threading.Event | None = None,
    condition: FlightCondition | None = None,
    rate_hz: float | None = None,
    pilot: PilotControls | None = None,
    transonic: TransonicLaw | None = None,
) -> Flight:
    """Fly ``plan`` from a trim at ``condition`` (None: the script's test point).

    ``on_frame(t_s, values)`` receives each telemetry frame as it is made, ``rate_hz`` frames
    a second (None: the aircraft's own, ``frame_period_s``); with ``realtime``
    the frames come paced by source time (``speed`` times real time), otherwise as fast as
    the machine goes. ``t_offset_s`` starts the source clock later (a demo flying scripts
    back to back keeps one clock); ``stop`` ends the flight at the next frame once set;
    ``pilot`` moves the controls instead of the script's (a recorded flight's, for
    ``plan.duration_s``); ``transonic`` flies a built-in airframe with that transonic truth
    (``aircraft.transonic``), which no model of the bank has.
    """
    flown = level_condition(plan, condition)
    dt_s = frame_period_s(aircraft, rate_hz)
    sim: FlightSimulator | JSBSimFlight
    if aircraft.startswith("jsbsim:"):
        # JSBSim flies its own flight-control system; its actuators' limits are its XML's.
        sim = JSBSimFlight(aircraft, flown, dt_s=dt_s, limits=LimitRecord())
        trim: dict[str, Any] = {"commands": sim.trim_commands}
    else:
        model = make_aircraft(aircraft, xcg=flown.xcg, weight_lb=flown.weight_lb)
        if transonic is not None:
            from overplot.aircraft.f16 import F16

            if not isinstance(model, F16):
                raise AircraftError(f"{aircraft}: a transonic truth is for the F-16 airframes")
            model = replace(model, transonic=transonic)
        trim_point = trim_aircraft(model, flown)
        sim = FlightSimulator(model, flight_control_system(aircraft), trim_point)
        trim = {
            "state": trim_point.state,
            "controls": trim_point.controls,
            "outputs": trim_point.outputs,
        }
    pilot = pilot or Pilot(plan, dt_s=dt_s, seed=seed)
    instruments = Instrumentation(seed=seed + 1, enabled=instrumented)
    flight = Flight(channels=aircraft_channels(aircraft))
    frames = round(plan.duration_s / dt_s)
    start = time.monotonic()
    for k in range(frames):
        if stop is not None and stop.is_set():
            break  # the run ends early: the truth covers what was flown
        t_s = k * dt_s
        controls = pilot.controls(t_s)
        values = instruments.measure(t_s, sim.telemetry_truth(controls))
        if realtime:
            wait = start + t_s / speed - time.monotonic()
            if wait > 0:
                time.sleep(wait)
        flight.frames.append((t_offset_s + t_s, values))
        if on_frame:
            on_frame(t_offset_s + t_s, values)
        sim.advance_frame(controls)
        if not sim.finite:
            raise RuntimeError(f"the simulation diverged at t = {t_s:.3f} s")
    assert isinstance(sim.limits, LimitRecord)  # both simulators record into one
    limits = sim.limits.intervals
    assert flown.vt_fps is not None  # level_condition gives a true airspeed
    asked = {"vt_fps": flown.vt_fps, "alt_ft": flown.alt_ft}
    asked |= {k: v for k in ("xcg", "weight_lb") if (v := getattr(flown, k)) is not None}
    if condition is not None and condition.mach is not None:
        asked["mach"] = condition.mach  # the speed as asked, beside the vt it was flown at
    flight.truth = _truth(plan, aircraft, asked, trim, limits, instruments, seed)
    flight.truth["rate_hz"] = 1.0 / dt_s
    if transonic is not None:
        flight.truth["transonic"] = asdict(transonic)
    if isinstance(sim, JSBSimFlight):  # the limits judged against (none: not read)
        flight.truth["actuator_limits"] = {
            s: {"min": lim.min, "max": lim.max, "rate_dps": lim.rate_dps}
            for s, lim in sim.actuators.items()
        }
    return flight
