"""The nonlinear prediction: the full 6-DOF model flown by its nonlinear flight-control
system (limits on), driven by the measured pilot inputs, beside the linear model.

This is what the paper could do only after the flight (its Fig. 8): a prediction that follows
the aircraft through a rate saturation, which the linear model cannot. It starts from a trim
of the model at the flight condition captured at initialize, and reports perturbations from
that start, as the linear model does.

It flies compiled (``fcs.compiled_loop``, about 0.07 ms a frame against 0.5-0.8 ms) where
the airframe is the F-16 kernel's, as the demo's and x29like's are; ``compiled`` says whether
it did.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from overplot.aircraft.model import FlightCondition
from overplot.aircraft.registry import make_aircraft, trim_aircraft
from overplot.channels import PILOT_CONTROLS
from overplot.fcs.closed_loop import ClosedLoopAircraft
from overplot.fcs.compiled_loop import CompiledClosedLoop, compilable, compilable_airframe
from overplot.fcs.demo import FLIGHT_CONTROL_SYSTEMS, flight_control_system
from overplot.lti.card import ModelCard


class NonlinearPredictor:
    """The closed-loop nonlinear aircraft of a test point, as a prediction source."""

    source = "nonlinear"

    def __init__(
        self, aircraft: str, *, condition: Mapping[str, float], outputs: tuple[str, ...]
    ) -> None:
        self.aircraft_name = aircraft
        self.model = make_aircraft(aircraft)
        self.fcs = flight_control_system(aircraft)
        self.condition = dict(condition)
        self._outputs = outputs
        self._loop: ClosedLoopAircraft | None = None
        self._compiled: CompiledClosedLoop | None = None
        self._start: dict[str, float] = {}

    @property
    def compiled(self) -> bool:
        """Whether the closed loop flies compiled (False: in Python, about ten times slower);
        known before the first reset (it is the airframe's kind)."""
        return compilable_airframe(self.model)

    @property
    def inputs(self) -> tuple[str, ...]:
        return PILOT_CONTROLS

    @property
    def outputs(self) -> tuple[str, ...]:
        return self._outputs

    def reset(self, trim: Mapping[str, float]) -> None:
        """Trim the model where the flight was captured (its speed and altitude, else the
        test point's), and start the closed loop there."""
        vt = trim.get("vt_fps", self.condition["vt_fps"])
        alt = trim.get("alt_ft", self.condition["alt_ft"])
        point = trim_aircraft(self.model, FlightCondition(alt_ft=alt, vt_fps=vt))
        self._loop = ClosedLoopAircraft(self.model, self.fcs, point)
        self._compiled = CompiledClosedLoop(self._loop) if compilable(self._loop) else None
        self._start = self._read()

    def _read(self) -> dict[str, float]:
        assert self._loop is not None
        values = self._loop.true_outputs()
        for i, surface in enumerate(self._loop.surfaces):
            values[surface] = self._loop.actuator_state[i][0]
        return values

    def step(self, inputs: Mapping[str, float]) -> dict[str, float]:
        """Perturbation pilot inputs in (measured minus trim); perturbations out, read at the
        frame instant before the frame is flown (as the telemetry samples)."""
        if self._loop is None:
            raise RuntimeError("the nonlinear prediction is stepped before it was reset")
        start = self._start
        if self._compiled is not None:
            loop = self._compiled
            row = loop.fly(np.array([inputs[name] for name in PILOT_CONTROLS]))[0]
            now = dict(zip((*loop.output_names, *loop.surfaces), row.tolist(), strict=True))
            return {c: now[c] - start[c] for c in self._outputs if c in now}
        now = self._read()
        out = {c: now[c] - start[c] for c in self._outputs if c in now}
        self._loop.advance_frame({name: inputs[name] for name in PILOT_CONTROLS})
        return out


def nonlinear_aircraft(cards: Mapping[str, ModelCard]) -> str | None:
    """The aircraft of a test point's nonlinear prediction: the cards' aircraft where it has
    a flight-control system in overplot (the demonstrator); None otherwise."""
    aircraft = next(iter(cards.values())).provenance.get("aircraft", "")
    return aircraft if aircraft in FLIGHT_CONTROL_SYSTEMS else None


def nonlinear_predictors(cards: Mapping[str, ModelCard]) -> list[NonlinearPredictor]:
    """A nonlinear prediction for a test point whose aircraft has one (``nonlinear_aircraft``);
    none otherwise."""
    aircraft = nonlinear_aircraft(cards)
    if aircraft is None:
        return []
    card = next(iter(cards.values()))
    outputs = tuple(
        dict.fromkeys(
            o for c in cards.values() for o in c.model.outputs if not o.endswith("_rate_dps")
        )
    )
    return [NonlinearPredictor(aircraft, condition=card.condition, outputs=outputs)]
