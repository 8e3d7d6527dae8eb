"""The engine's replay is paced by the one replay clock (``telemetry.replay``): frames are fed
at source time over ``speed`` on the clock given, and as fast as possible at speed 0."""

import numpy as np
import pytest

from overplot.bank.build import build_testpoint
from overplot.bank.testpoints import parse_cards
from overplot.channels import Schema
from overplot.compare.replay import replay
from overplot.lti.card import ModelCard
from overplot.sim.pilot import script
from overplot.sim.run import fly
from overplot.telemetry.frame import Frame
from overplot.telemetry.replay import VirtualClock

POINT = (
    '[[testpoint]]\nname = "P"\naircraft = "demo"\nvt_fps = 600\nalt_ft = 10000\ndrive = "stick"\n'
)


@pytest.fixture(scope="module")
def cards() -> dict[str, ModelCard]:
    return {c.axis: c for c in build_testpoint(parse_cards(POINT)[0])}


@pytest.fixture(scope="module")
def frames() -> list[Frame]:
    flight = fly(script("x29-fig6"), seed=3)
    schema = Schema.of(flight.channels)
    rows = flight.frames[:160]  # four seconds at 40 Hz
    return [Frame(t, schema, np.array([v[c] for c in schema.names])) for t, v in rows]


@pytest.mark.parametrize("speed", [1.0, 4.0])
def test_the_engine_is_fed_at_source_time_over_speed(
    cards: dict[str, ModelCard], frames: list[Frame], speed: float
) -> None:
    clock = VirtualClock(start=50.0)
    fed: list[tuple[float, float]] = []  # (tick, s; when it was paired, on the clock)
    run = replay(
        frames,
        cards,
        speed=speed,
        clock=clock,
        on_paired=lambda p: fed.append((p.t_s, clock.now())),
        nonlinear=False,
    )
    t0 = frames[0].t_s
    assert clock.deadlines == [50.0 + (f.t_s - t0) / speed for f in frames[1:]]
    assert clock.slept_s == pytest.approx((frames[-1].t_s - t0) / speed)
    assert run.metrics["frames"] == len(fed) > 100
    # a tick is paired once its frame has come: never before that frame was due
    assert all(now >= 50.0 + (t - t0) / speed - 1e-9 for t, now in fed)


def test_as_fast_as_possible_never_waits(cards: dict[str, ModelCard], frames: list[Frame]) -> None:
    clock = VirtualClock()
    replay(frames, cards, speed=0.0, clock=clock, nonlinear=False)
    assert clock.deadlines == [] and clock.slept_s == 0.0
