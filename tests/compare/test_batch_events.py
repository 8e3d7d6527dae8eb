"""The batch span detectors (``batch_events.span_events``, one compiled walk of a flight)
against the live ``SpanDetector`` stepped over every tick: the same events, opened and closed
on the same ticks; the divergences' bands (``band_outside``) against the live
``ToleranceBand``."""

import numpy as np
import pytest

from overplot.compare.batch_events import band_outside, span_events, span_runs
from overplot.compare.detectors import (
    Event,
    SpanDetector,
    ToleranceBand,
    divergence,
    position_limit,
)
from overplot.compare.noise import BAND_NOISE_SIGMA, widened
from overplot.compare.saturation import PositionNoise
from overplot.lti.card import SurfaceLimits, Tolerance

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


@pytest.mark.parametrize("seed", range(8))
def test_span_runs_close_where_the_stepped_detector_closes(seed: int) -> None:
    """The tick each event closes on (-1: by ``finish``) and its last true tick are the
    stepped detector's."""
    rng = np.random.default_rng(200 + seed)
    n = 1200
    ticks = np.round(3.7 + np.arange(n) * DT_S, 9)
    lengths = rng.integers(1, 16, size=n)
    active = np.repeat(np.arange(lengths.size) % 2 == 1, lengths)[:n]
    starts = [0, *sorted(rng.choice(np.arange(1, n), size=8, replace=False).tolist())]
    want = []
    for a, b in zip(starts, [*starts[1:], n], strict=True):
        detector = make("position")
        for i in range(a, b):
            event = detector.update(float(ticks[i]), bool(active[i]))
            if event is not None and event.t_end is not None:
                want.append((event.t_end, i))
        if (event := detector.finish()) is not None:
            want.append((event.t_end, -1))
    got = span_runs(make("position"), ticks, active, starts)
    assert [(float(ticks[last]), close) for _, last, close, _ in got] == want
    assert [e.t_end for *_, e in got] == [t for t, _ in want]


@pytest.mark.parametrize("seed", range(8))
def test_band_outside_is_the_live_band(seed: int) -> None:
    """Each tick outside its band as the live ``ToleranceBand`` says, restarted at each
    maneuver and segment, widened by each segment's noise (NaN: none), residuals at the
    band's edge to rounding, NaN samples."""
    rng = np.random.default_rng(300 + seed)
    n = 3000
    measured = rng.normal(0.0, 2.0, n) * np.repeat(rng.uniform(0.1, 3.0, 30), 100)
    measured[rng.random(n) < 0.02] = np.nan
    starts = [0, *sorted(rng.choice(np.arange(1, n), size=9, replace=False).tolist())]
    restarts = sorted({*starts, *rng.choice(np.arange(1, n), size=20).tolist()})
    noise = rng.choice([np.nan, 0.0, 0.01, 0.2], size=len(starts))
    tolerance = Tolerance(abs=0.5, rel=0.1)
    band = ToleranceBand(tolerance)
    widths = np.empty(n)
    for i in range(n):
        if i in starts:
            band = ToleranceBand(tolerance, float(noise[starts.index(i)]))
        if i in restarts:
            band.reset()
        widths[i] = band.width(float(measured[i]))
    side = rng.choice([-1.0, 1.0], size=n)
    off = rng.choice([0.0, 0.0, 1e-15, -1e-15, 0.3, -0.3], size=n)
    predicted = measured + side * widths * (1.0 + off)  # many on the edge, to rounding
    predicted[rng.random(n) < 0.02] = np.nan
    want = np.abs(measured - predicted) > widths
    outside, close, base, segment = band_outside(
        measured, predicted, np.asarray(restarts), np.asarray(starts), tolerance.abs,
        tolerance.rel, noise, BAND_NOISE_SIGMA,
    )  # fmt: skip
    for i, b, k in zip(close.tolist(), base.tolist(), segment.tolist(), strict=True):
        outside[i] = abs(float(measured[i]) - float(predicted[i])) > widened(b, float(noise[k]))
    assert outside.tolist() == want.tolist()
    assert close.size > 0 and want.any() and not want.all()
