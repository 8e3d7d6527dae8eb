"""The demo airframe trimmed at DEMO-TP1 and its continuous pitch linearization, shared by
the tests of the flight-control system's two realizations."""

from dataclasses import dataclass

import pytest

from overplot.aircraft.model import AircraftModel, TrimPoint
from overplot.aircraft.registry import linearize_aircraft, make_aircraft, trim_aircraft
from overplot.bank.build import SURFACE_DRIVEN
from overplot.bank.testpoints import TestPoint
from overplot.lti.statespace import StateSpace

DEMO_TP1 = "DEMO-TP1-600FPS-H10K"


@dataclass(frozen=True)
class Trimmed:
    aircraft: AircraftModel
    point: TrimPoint


@pytest.fixture(scope="session")
def demo_trim(demo_points: dict[str, TestPoint]) -> Trimmed:
    """The demo aircraft trimmed at DEMO-TP1's condition (600 ft/s, 10,000 ft)."""
    aircraft = make_aircraft("demo")
    return Trimmed(aircraft, trim_aircraft(aircraft, demo_points[DEMO_TP1].condition))


@pytest.fixture(scope="session")
def pitch_airframe(demo_trim: Trimmed) -> StateSpace:
    """The continuous longitudinal airframe there, driven by the elevator."""
    form = SURFACE_DRIVEN["longitudinal"]
    return linearize_aircraft(
        demo_trim.aircraft, demo_trim.point, states=form.states, inputs=form.inputs,
        outputs=form.outputs,
    )  # fmt: skip
