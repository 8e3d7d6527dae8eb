"""Flying a script: trim at the script's test point, then frame after frame, paced in real
time or as fast as possible, handing each telemetry frame on and recording the truth."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

from overplot.aircraft.jsbsim.flight import JSBSimFlight
from overplot.aircraft.model import FlightCondition
from overplot.aircraft.registry import make_aircraft, trim_aircraft
from overplot.fcs.demo import flight_control_system
from overplot.sim.flight import TELEMETRY_CHANNELS, FlightSimulator
from overplot.sim.measurement import Instrumentation
from overplot.sim.pilot import Pilot, Script

FrameSink = Callable[[float, dict[str, float]], None]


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
        "condition": {"vt_fps": plan.vt_fps, "alt_ft": plan.alt_ft},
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
    pilot: PilotControls | None = None,
) -> Flight:
    """Fly ``plan`` from a trim at its test point.

    ``on_frame(t_s, values)`` receives each telemetry frame as it is made; with ``realtime``
    the frames come paced by source time (``speed`` times real time), otherwise as fast as
    the machine goes. ``t_offset_s`` starts the source clock later (a demo flying scripts
    back to back keeps one clock); ``stop`` ends the flight at the next frame once set;
    ``pilot`` moves the controls instead of the script's (a recorded flight's, for
    ``plan.duration_s``).
    """
    condition = FlightCondition(alt_ft=plan.alt_ft, vt_fps=plan.vt_fps)
    sim: FlightSimulator | JSBSimFlight
    if aircraft.startswith("jsbsim:"):
        # JSBSim flies its own flight-control system: no overplot FCS, no limit record.
        sim = JSBSimFlight(aircraft, condition)
        dt_s = 0.025
        trim: dict[str, Any] = {"commands": sim.trim_commands}
    else:
        model = make_aircraft(aircraft)
        trim_point = trim_aircraft(model, condition)
        fcs = flight_control_system(aircraft)
        sim = FlightSimulator(model, fcs, trim_point)
        dt_s = fcs.dt_s
        trim = {
            "state": trim_point.state,
            "controls": trim_point.controls,
            "outputs": trim_point.outputs,
        }
    pilot = pilot or Pilot(plan, dt_s=dt_s, seed=seed)
    instruments = Instrumentation(seed=seed + 1, enabled=instrumented)
    flight = Flight(channels=TELEMETRY_CHANNELS)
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
    limits = sim.limits.intervals if isinstance(sim, FlightSimulator) else {}
    flight.truth = _truth(plan, aircraft, trim, limits, instruments, seed)
    return flight
