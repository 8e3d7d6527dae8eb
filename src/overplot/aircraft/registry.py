"""Aircraft by name (DESIGN.md: ``f16``, ``demo``, ``x29like``, ``jsbsim:NAME``), and the trim and
linearization that suit each: the built-in models use overplot's own, a JSBSim aircraft its
adapter's (JSBSim's trim). The rest of overplot does not know which it has."""

from __future__ import annotations

from collections.abc import Sequence

from overplot.aircraft.model import (
    AircraftModel,
    FlightCondition,
    HasOwnLinearization,
    HasOwnTrim,
    TrimPoint,
)
from overplot.errors import AircraftError
from overplot.lti.statespace import StateSpace

AIRCRAFT_NAMES = ("f16", "demo", "x29like", "jsbsim:NAME")


def make_aircraft(
    name: str, *, xcg: float | None = None, weight_lb: float | None = None
) -> AircraftModel:
    """The aircraft model called ``name``; ``xcg`` (fraction of the mean aerodynamic chord)
    and ``weight_lb`` override its defaults where the model has them."""
    if name == "f16":
        from overplot.aircraft.f16 import F16

        return F16(xcg=0.35 if xcg is None else xcg, weight_lb=weight_lb)
    if name.startswith("jsbsim:"):
        from overplot.aircraft.jsbsim.adapter import JSBSimAircraft

        if xcg is not None or weight_lb is not None:
            raise AircraftError(f"{name}: xcg and weight_lb come from the JSBSim aircraft file")
        return JSBSimAircraft(name.removeprefix("jsbsim:"))
    if name == "demo":
        from overplot.aircraft.demo import DEMO_XCG, DemoAircraft

        return DemoAircraft(xcg=DEMO_XCG if xcg is None else xcg, weight_lb=weight_lb)
    if name == "x29like":
        from overplot.aircraft.x29like import X29Like

        return X29Like(xcg=X29Like.xcg if xcg is None else xcg, weight_lb=weight_lb)
    raise AircraftError(f"unknown aircraft {name!r}; expected one of {', '.join(AIRCRAFT_NAMES)}")


def trim_aircraft(aircraft: AircraftModel, condition: FlightCondition) -> TrimPoint:
    """Trim with the aircraft's own trim if it has one (JSBSim), overplot's otherwise."""
    if isinstance(aircraft, HasOwnTrim):
        return aircraft.trim(condition)
    from overplot.aircraft.trim import trim

    return trim(aircraft, condition)


def linearize_aircraft(
    aircraft: AircraftModel,
    trim_point: TrimPoint,
    *,
    states: Sequence[str] | None = None,
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
) -> StateSpace:
    """The continuous linear model about a trim, with the named subsets (all by default).

    Raises
    ------
    UnknownNameError
        For a name the aircraft does not have (checked here, whichever linearization runs).
    """
    from overplot.aircraft.linearize import linearize, selected

    states = selected("state", states, aircraft.state_names)
    inputs = selected("input", inputs, aircraft.control_names)
    outputs = selected("output", outputs, aircraft.output_names)
    if isinstance(aircraft, HasOwnLinearization):
        return aircraft.linearize(trim_point, states=states, inputs=inputs, outputs=outputs)
    return linearize(aircraft, trim_point, states=states, inputs=inputs, outputs=outputs)
