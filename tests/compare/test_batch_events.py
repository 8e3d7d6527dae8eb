"""The span detectors' events found from runs (``batch_events.span_events``) against the live
``SpanDetector`` stepped over every tick: the same events, opened on the same ticks."""

import numpy as np
import pytest

from overplot.compare.batch_events import (
    SegmentTicks,
    segment_events,
    span_events,
    surfaces_may_act,
)
from overplot.compare.detectors import Event, SpanDetector, divergence, position_limit
from overplot.compare.saturation import PositionNoise
from overplot.compare.session import ComparisonSession
from overplot.lti.card import ModelCard, SurfaceLimits

DT_S = 0.025


def stepped(
    detector: SpanDetector, ticks: np.ndarray, active: np.ndarray
) -> list[tuple[int, Event]]:
    out = []
    for i, (t, a) in enumerate(zip(ticks.tolist(), active.tolist(), strict=True)):
        event = detector.update(t, bool(a))
        if event is not None and event.t_end is None:
            out.append((i, event))
    detector.finish()
    return out


def make(kind: str) -> SpanDetector:
    if kind == "divergence":
        return divergence("q_dps", "linear", dt_s=DT_S)
    return position_limit("elevator_deg", SurfaceLimits(min=-25.0, max=25.0), dt_s=DT_S)


def test_runs_closed_form() -> None:
    ticks = np.round(100.0 + np.arange(60) * DT_S, 9)
    active = np.zeros(60, dtype=bool)
    active[5:16] = True  # 11 ticks: opens on its tenth tick (0.25 s held), closes at 15
    active[18] = True  # three ticks on: the first tick beyond the bridge is true, runs merge
    active[30:33] = True  # too short for the hold
    ((at, event),) = span_events(make("divergence"), ticks, active)
    assert at == 15
    assert (event.t_start, event.t_end) == (ticks[5], ticks[18])


@pytest.mark.parametrize("kind", ["divergence", "position"])
@pytest.mark.parametrize("seed", range(20))
def test_runs_are_the_stepped_detectors(kind: str, seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = 2000
    ticks = np.round(37.1 + np.arange(n) * DT_S, 9)
    # runs and gaps of every length about the hold and the bridge
    lengths = rng.integers(1, 16, size=n)
    active = np.repeat(np.arange(lengths.size) % 2 == 1, lengths)[:n]
    want = stepped(make(kind), ticks, active)
    got = span_events(make(kind), ticks, active)
    assert [(i, e.to_dict()) for i, e in got] == [(i, e.to_dict()) for i, e in want]
    assert want


@pytest.mark.parametrize("seed", range(10))
def test_resets_are_a_fresh_detector_per_segment(seed: int) -> None:
    """One call over segments (``resets``) gives what a fresh detector per segment gives,
    each finished at its segment's end, the ticks counted over the whole."""
    rng = np.random.default_rng(100 + seed)
    n = 1500
    ticks = np.round(12.3 + np.arange(n) * DT_S, 9)
    lengths = rng.integers(1, 16, size=n)
    active = np.repeat(np.arange(lengths.size) % 2 == 1, lengths)[:n]
    starts = [0, *sorted(rng.choice(np.arange(1, n), size=12, replace=False).tolist())]
    want = []
    for a, b in zip(starts, [*starts[1:], n], strict=True):
        want += [(a + i, e) for i, e in stepped(make("divergence"), ticks[a:b], active[a:b])]
    got = span_events(make("divergence"), ticks, active, starts)
    assert [(i, e.to_dict()) for i, e in got] == [(i, e.to_dict()) for i, e in want]
    assert len(want) > 10


@pytest.mark.parametrize("samples", [1, 2, 3, 4, 21, 200])
def test_position_noise_rows_is_of_each_row(samples: int) -> None:
    """The surfaces' trim-window noise as rows equals ``PositionNoise.of`` of each row: white
    noise, quantized positions, a still surface, a NaN sample, a row all NaN."""
    rng = np.random.default_rng(samples)
    rows = rng.normal(0.0, 0.03, (12, samples)) + rng.uniform(-5.0, 5.0, (12, 1))
    rows[1:4] = np.round(rows[1:4] / 0.05) * 0.05  # quantized to 0.05 deg
    rows[4] = 1.5  # still: no step at all
    rows[5, samples // 2] = np.nan
    rows[6] = np.nan
    got = PositionNoise.rows(rows)
    assert got == [PositionNoise.of(row.tolist()) for row in rows]
    if samples >= 21:
        assert got[1].lsb == pytest.approx(0.05) and got[4] == PositionNoise(0.0, 0.0)


@pytest.mark.parametrize("seed", range(6))
def test_a_segment_no_surface_can_act_on_has_no_surface_event(
    seed: int, demo_cards: dict[str, ModelCard]
) -> None:
    """Where ``surfaces_may_act`` says no, the live detectors stepped over the segment find
    nothing: a quiet segment (steps to half the rate limit, noise up to the widest margin),
    one with a burst on the rate limit, one that touches the travel."""
    session = ComparisonSession(demo_cards)
    limits = {s: lim for s, lim in session.detection.limits.items() if lim.rate_dps}
    rng = np.random.default_rng(seed)
    size, starts = 300, [0, 100, 200]
    ticks = np.round(50.0 + np.arange(size) * DT_S, 9)
    measured = {}
    for s, lim in limits.items():
        step = lim.rate_dps * DT_S  # type: ignore[operator]
        steps = rng.uniform(0.0, 0.499, size) * step * (-1.0) ** np.arange(size)  # zigzag
        steps[140:145] = step  # five steps on the limit: a rate saturation
        x = np.cumsum(steps)
        x[250] = lim.max
        measured[s] = x
    assert surfaces_may_act(session, measured, starts) == [False, True, True]
    noise = {  # a rate detector's margin up to its widest: 5 sqrt(2) sigma near half a step
        s: PositionNoise(sigma=0.07 * rng.random() * lim.rate_dps * DT_S)  # type: ignore[operator]
        for s, lim in limits.items()
    }
    found = []
    for k, a in enumerate(starts):
        cut = slice(a, [*starts, size][k + 1])
        seg = SegmentTicks(ticks[cut], {s: x[cut] for s, x in measured.items()}, {}, {})
        found.append(segment_events(session, seg, {}, noise))
    assert found[0] == []
    assert {e.kind for e in found[1]} == {"rate_saturation"}
