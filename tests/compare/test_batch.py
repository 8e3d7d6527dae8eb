"""The batch path (``compare.batch``) against the live path (``compare.replay``, the
reference) on the demo's flights: the same ticks and maneuvers, predictions within 1e-9, the
same events (kind, channel, t_start, t_end), the same metrics and verdicts."""

import math
from typing import Any

import numpy as np
import pytest

from overplot.channels import PILOT_CONTROLS, Schema
from overplot.compare.batch import NotBatchableError, _window_mean, batch_replay
from overplot.compare.replay import (
    QUIET_RATE_DPS,
    QUIET_STICK_IN,
    RATES,
    EngineRun,
    at_trim,
    at_trim_rows,
    replay,
)
from overplot.lti.card import ModelCard
from overplot.sim.pilot import demo_sequence, script
from overplot.sim.run import fly
from overplot.telemetry.frame import Frame

FLIGHTS = [
    ("x29-fig6", 3),  # a pitch doublet set and a rap: the rap saturates the elevator's rate
    ("x29-fig7", 4),
    ("short-raps", 21),
    ("long-rap", 22),
    ("campaign", 5),  # the demo campaign's kind of flight: fig6 then fig7, 38 s
    ("x29-fig6-travel", 3),  # fig6 with its elevator put on the travel twice (chattering)
]
TRAVEL_S = ((6.0, 6.3), (6.36, 6.5), (12.0, 12.2))
"""Where the travel variant's elevator reads its card's maximum (three spans, each its own
event: the gaps between are longer than the position detector's two-frame bridge)."""


def _on_travel(frames: list[Frame], top_deg: float) -> list[Frame]:
    out = []
    for f in frames:
        values = f.values.copy()
        if any(t0 <= f.t_s <= t1 for t0, t1 in TRAVEL_S):
            values[f.schema.index("elevator_deg")] = top_deg
        out.append(Frame(f.t_s, f.schema, values))
    return out


def frames_of(name: str, seed: int, top_deg: float = 25.0) -> list[Frame]:
    plan = demo_sequence(38.0) if name == "campaign" else script(name.removesuffix("-travel"))
    flight = fly(plan, seed=seed)
    schema = Schema.of(flight.channels)
    frames = [Frame(t, schema, np.array([v[c] for c in schema.names])) for t, v in flight.frames]
    return _on_travel(frames, top_deg) if name.endswith("-travel") else frames


@pytest.fixture(scope="module", params=FLIGHTS, ids=[f[0] for f in FLIGHTS])
def both(request: pytest.FixtureRequest, demo_cards: dict[str, ModelCard]) -> tuple[Any, Any]:
    top = demo_cards["longitudinal"].limits["elevator_deg"].max
    frames = frames_of(*request.param, top_deg=top)
    return replay(frames, demo_cards, nonlinear=False), batch_replay(frames, demo_cards)


def _same(a: Any, b: Any, where: str = "") -> None:
    """Equal documents: numbers within 1e-9 (relative above 1), everything else exactly."""
    if isinstance(a, dict):
        assert set(a) == set(b), where
        for k in a:
            _same(a[k], b[k], f"{where}/{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _same(x, y, f"{where}[{i}]")
    elif isinstance(a, float) and isinstance(b, float):
        assert (math.isnan(a) and math.isnan(b)) or abs(a - b) <= 1e-9 * max(1.0, abs(a)), where
    else:
        assert a == b, where


def test_the_ticks_maneuvers_and_predictions_are_the_live_ones(both: tuple[Any, Any]) -> None:
    live, batch = both
    assert isinstance(live, EngineRun)
    assert [p.t_s for p in live.paired] == batch.t_s.tolist()
    assert [p.maneuver for p in live.paired] == batch.number.tolist()
    assert live.session.initializations == batch.initializations
    assert batch.maneuvers
    for source in live.session.sources:
        for channel in live.session.channels:
            ours = np.array([p.predicted[source].get(channel, np.nan) for p in live.paired])
            np.testing.assert_allclose(batch.predicted[source][channel], ours, rtol=0, atol=1e-9)
    for channel in live.session.flight_channels:
        ours = np.array([p.flight.get(channel, np.nan) for p in live.paired])
        np.testing.assert_allclose(batch.flight[channel], ours, rtol=0, atol=1e-9)


def test_the_events_are_the_live_ones(both: tuple[Any, Any]) -> None:
    live, batch = both
    key = [(e.kind, e.channel, e.t_start, e.t_end) for e in live.session.events]
    assert key == [(e.kind, e.channel, e.t_start, e.t_end) for e in batch.events]
    assert [e.detail for e in live.session.events] == [e.detail for e in batch.events]


def test_the_metrics_and_verdicts_are_the_live_ones(both: tuple[Any, Any]) -> None:
    live, batch = both
    _same(live.metrics, batch.metrics)


def test_the_rap_saturates_the_rate_and_a_stick_held_reaches_the_travel(
    demo_cards: dict[str, ModelCard],
) -> None:
    """The flights above carry the limit events the batch detectors must reproduce."""
    top = demo_cards["longitudinal"].limits["elevator_deg"].max
    kinds = set()
    for name, seed in FLIGHTS:
        run = batch_replay(frames_of(name, seed, top_deg=top), demo_cards)
        kinds |= {e.kind for e in run.events}
        if name.endswith("-travel"):
            travel = [e for e in run.events if e.kind == "position_limit"]
            assert len(travel) == len(TRAVEL_S)
            for (t0, t1), e in zip(TRAVEL_S, travel, strict=True):
                assert e.t_end is not None
                assert abs(e.t_start - t0) <= 0.025 + 1e-9 and abs(e.t_end - t1) <= 0.025 + 1e-9
    assert {"rate_saturation", "demanded_rate", "position_limit", "divergence"} <= kinds


def test_a_flight_with_a_gap_is_left_to_the_live_path(demo_cards: dict[str, ModelCard]) -> None:
    frames = frames_of("x29-fig6", 3)
    with pytest.raises(NotBatchableError, match="gap"):
        batch_replay(frames[:200] + frames[260:], demo_cards)


def test_the_nonlinear_prediction_is_the_live_predictors_on_the_same_ticks(
    demo_cards: dict[str, ModelCard],
) -> None:
    frames = frames_of("x29-fig6", 3)
    live = replay(frames, demo_cards)
    batch = batch_replay(frames, demo_cards, nonlinear=True)
    assert "nonlinear" in live.session.sources
    for channel in live.session.channels:
        ours = np.array([p.predicted["nonlinear"].get(channel, np.nan) for p in live.paired])
        np.testing.assert_allclose(batch.predicted["nonlinear"][channel], ours, atol=1e-9)
    assert [(e.kind, e.channel, e.t_start, e.t_end) for e in live.session.events] == [
        (e.kind, e.channel, e.t_start, e.t_end) for e in batch.events
    ]
    _same(live.metrics, batch.metrics)


@pytest.mark.parametrize("samples", [1, 3, 7, 8, 9, 15, 16, 17, 21, 40, 129, 300])
def test_the_trims_mean_is_nanmeans_to_the_bit(samples: int) -> None:
    rng = np.random.default_rng(samples)
    window = rng.normal(0.0, 1.0, (12, samples)) * 10.0 ** rng.integers(-6, 6, (12, 1))
    assert np.array_equal(_window_mean(window), np.nanmean(window, axis=1))
    window[3, 0] = window[7, -1] = math.nan  # a NaN: nanmean's own mean of the rest
    window[5, :] = math.nan
    with np.errstate(all="ignore"), pytest.warns(RuntimeWarning):
        want = np.nanmean(window, axis=1)
    with np.errstate(all="ignore"), pytest.warns(RuntimeWarning):
        got = _window_mean(window)
    assert np.array_equal(got, want, equal_nan=True)


def test_at_trim_over_a_flights_columns_is_the_frames_rule() -> None:
    """The compiled pass over a flight's strided columns judges every frame as the live
    watcher's call on that frame's numbers: at and just inside the limits, NaN, a lacking
    channel (quiet)."""
    limits = [QUIET_RATE_DPS] * len(RATES) + [QUIET_STICK_IN] * len(PILOT_CONTROLS)
    names = [*RATES, *PILOT_CONTROLS]
    rng = np.random.default_rng(7)
    picks = [0.0, math.nan, math.inf]
    values = np.empty((400, len(names) + 1))  # one more column: the flight's strided
    for j, limit in enumerate(limits):
        edge = [limit, -limit, np.nextafter(limit, 0.0), -np.nextafter(limit, 0.0)]
        values[:, j] = rng.choice(edge + picks + list(rng.uniform(-2, 2, 3) * limit), 400)
    for lacking in ([], ["p_dps"], list(PILOT_CONTROLS)):
        columns = {n: values[:, j] for j, n in enumerate(names) if n not in lacking}
        frames = [{n: float(v[r]) for n, v in columns.items()} for r in range(400)]
        assert at_trim_rows(columns).tolist() == [at_trim(f) for f in frames]
