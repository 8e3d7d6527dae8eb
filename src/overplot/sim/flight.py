"""The aircraft itself, for the demo and the tests: the closed-loop aircraft of
``fcs.closed_loop`` (the nonlinear 6-DOF airframe flown by its nonlinear flight-control
system, whose per-frame order is written there), with a record of the truth: when each
actuator sat on a limit, fine step by fine step.

The simulator shares no code with the linear predictor except the flight-control system's
description; the engine's nonlinear prediction flies the same closed-loop model, as the
paper's post-flight nonlinear simulation flew the same aerodynamic data base.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from overplot.aircraft.model import AircraftModel, TrimPoint
from overplot.channels import STANDARD_CHANNELS, SURFACES
from overplot.fcs.closed_loop import ClosedLoopAircraft
from overplot.fcs.demo import DEMO_FCS
from overplot.fcs.description import FlightControlSystem
from overplot.fcs.hardware import limits_reached


def telemetry_channels(surfaces: Iterable[str]) -> tuple[str, ...]:
    """The standard channels of an aircraft with ``surfaces`` (its flight-control system's
    actuators, ``FlightControlSystem.surfaces``): all but the surfaces it lacks."""
    has = set(surfaces)
    return tuple(c for c in STANDARD_CHANNELS if c not in SURFACES or c in has)


TELEMETRY_CHANNELS = telemetry_channels(DEMO_FCS.surfaces)
"""The demo's telemetry (and a JSBSim aircraft's: the same three primary surfaces)."""


@dataclass
class LimitRecord:
    """Intervals during which each actuator sat on a limit: (surface, kind) -> [(t0, t1)].

    An actuator chattering on its limit leaves it for a few milliseconds at a time; gaps up
    to ``merge_s`` are one interval.
    """

    merge_s: float = 0.0125
    intervals: dict[tuple[str, str], list[list[float]]] = field(default_factory=dict)

    def note(self, surface: str, kind: str, active: bool, t_s: float) -> None:
        if not active:
            return
        spans = self.intervals.setdefault((surface, kind), [])
        if spans and t_s - spans[-1][1] <= self.merge_s + 1e-12:
            spans[-1][1] = t_s
        else:
            spans.append([t_s, t_s])


class FlightSimulator(ClosedLoopAircraft):
    """The closed-loop aircraft as "the aircraft": it also records, fine step by fine step,
    when each actuator sat on a limit (the truth the detectors are checked against)."""

    def __init__(
        self,
        aircraft: AircraftModel,
        fcs: FlightControlSystem,
        trim_point: TrimPoint,
        *,
        substeps: int = 10,
    ) -> None:
        super().__init__(aircraft, fcs, trim_point, substeps=substeps)
        self.limits = LimitRecord()
        self.channels = telemetry_channels(fcs.surfaces)

    def after_fine_step(self) -> None:
        for i, surface in enumerate(self.surfaces):
            on_rate, on_stop = limits_reached(self._actuators[i], *self.actuator_state[i])
            self.limits.note(surface, "rate", on_rate, self.t_s)
            self.limits.note(surface, "position", on_stop, self.t_s)

    def telemetry_truth(self, pilot: dict[str, float]) -> dict[str, float]:
        """The true values of the telemetered channels now (before instrumentation)."""
        y = self.true_outputs()
        surfaces = {s: self.actuator_state[i][0] for i, s in enumerate(self.surfaces)}
        throttle = float(self.u[self._controls.index("throttle")])
        values = {**y, **surfaces, **pilot, "throttle": throttle}
        return {c: values[c] for c in self.channels}
