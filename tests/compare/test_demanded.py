"""Demanded against delivered: on the demo's x29-fig6 rap the augmented model (a linear
actuator) asks the elevator for more rate than its limit while the measured elevator sits on
it; the event's numbers against the card's model simulated on its own (python-control) and
the simulator's actuator."""

import math
import re

import control
import numpy as np
import pytest

from overplot.channels import Schema
from overplot.compare.detectors import Event
from overplot.compare.replay import EngineRun, replay
from overplot.compare.saturation import DemandWatch
from overplot.fcs.demo import flight_control_system
from overplot.lti.card import ModelCard
from overplot.sim.pilot import script
from overplot.sim.run import Flight, fly
from overplot.telemetry.frame import Frame

NUMBERS = re.compile(r"^elevator: the linear model demanded (\d+) deg/s, the actuator gave (\d+)$")


@pytest.fixture(scope="module")
def fig6() -> Flight:
    return fly(script("x29-fig6"), seed=31)


@pytest.fixture(scope="module")
def run(fig6: Flight, demo_cards_true: dict[str, ModelCard]) -> EngineRun:
    return replay(frames_of(fig6), demo_cards_true)


def frames_of(flight: Flight) -> list[Frame]:
    schema = Schema.of(flight.channels)
    return [Frame(t, schema, np.array([v[c] for c in schema.names])) for t, v in flight.frames]


def independent_rate(
    flight: Flight, card: ModelCard, t_init: float
) -> tuple[np.ndarray, np.ndarray]:
    """The card's elevator rate from ``t_init``: the stick minus its half-second mean,
    through the deadband, into the model stepped by python-control."""
    t = np.array([t for t, _ in flight.frames])
    stick = np.array([v["stick_pitch_in"] for _, v in flight.frames])
    trim = stick[(t >= t_init - 0.5 - 1e-9) & (t <= t_init + 1e-9)].mean()
    u = stick[t >= t_init - 1e-9] - trim
    half = card.deadbands["stick_pitch_in"]
    u = np.sign(u) * np.maximum(np.abs(u) - half, 0.0)
    m = card.model
    system = control.ss(m.A, m.B, m.C, m.D, card.dt_s)
    y = control.forced_response(system, U=u.reshape(1, -1)).outputs
    return t[t >= t_init - 1e-9], y[m.outputs.index("elevator_rate_dps")]


def test_the_rap_s_demanded_rate_is_the_model_s_and_the_delivered_the_actuator_s(
    fig6: Flight, run: EngineRun, demo_cards_true: dict[str, ModelCard]
) -> None:
    events = run.session.events
    saturations = [e for e in events if e.kind == "rate_saturation"]
    demands = [e for e in events if e.kind == "demanded_rate"]
    assert demands, "no demanded_rate event at the rap"
    limit = flight_control_system("demo").actuators["elevator_deg"].rate_limit_dps
    card = demo_cards_true["longitudinal"]
    dt = card.dt_s
    for demand in demands:
        # over a measured saturation's own span
        assert any((s.t_start, s.t_end) == (demand.t_start, demand.t_end) for s in saturations)
        match = NUMBERS.match(demand.detail)
        assert match, demand.detail
        asked, gave = (float(g) for g in match.groups())
        t_init = max(t for t in run.session.initializations if t <= demand.t_start)
        t, rate = independent_rate(fig6, card, t_init)
        assert demand.t_end is not None
        span = (t >= demand.t_start - dt - 1e-9) & (t <= demand.t_end + dt + 1e-9)
        peak = float(np.max(np.abs(rate[span])))
        assert peak > limit
        assert asked == pytest.approx(peak, abs=0.5)  # printed to the degree per second
        assert gave == pytest.approx(limit, abs=1.0)


def test_doublets_inside_the_limits_demand_nothing(run: EngineRun) -> None:
    assert all(e.t_start > 17.9 for e in run.session.events if e.kind.startswith("demanded"))


def test_a_demand_past_the_travel_names_both_positions_and_one_inside_none() -> None:
    watch = DemandWatch("demanded_travel", "elevator_deg", "linear", lo=-25.0, hi=25.0,
                        unit="deg", dt_s=0.025)  # fmt: skip
    stop = Event("position_limit", "elevator_deg", 1.0)
    for k in range(30, 60):  # the prediction rises to 27.5 deg; the stop held 1.0 .. 1.2 s
        t = k * 0.025
        watch.note(t, 20.0 + 7.5 * math.sin(math.pi * (t - 0.75) / 0.6), since_s=1.0)
    stop.t_end = 1.2
    demand = watch.closed(stop, delivered=24.9)
    assert demand is not None and (demand.t_start, demand.t_end) == (1.0, 1.2)
    assert demand.detail == "elevator: the linear model demanded 28 deg, the actuator gave 25"
    inside = DemandWatch("demanded_rate", "elevator_deg", "linear", lo=-60.0, hi=60.0,
                         unit="deg/s", dt_s=0.025)  # fmt: skip
    for k in range(10):
        inside.note(k * 0.025, -59.0, since_s=0.0)
    assert inside.closed(Event("rate_saturation", "elevator_deg", 0.0, 0.2), -59.5) is None
