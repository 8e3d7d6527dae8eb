"""The surfaces' detectors over a whole flight (``batch_surfaces``) against the live
``Detection`` reset at each segment and stepped over every tick: the same rate saturations,
position limits and demand events, in the same order."""

import math

import numpy as np
import pytest

from overplot.compare.batch_surfaces import ordered, surface_events
from overplot.compare.detection import Detection
from overplot.compare.detectors import Event
from overplot.compare.saturation import PositionNoise, limit_step_threshold
from overplot.lti.card import SurfaceLimits

DT_S = 0.025
LIMITS = {
    "elevator_deg": SurfaceLimits(min=-25.0, max=25.0, rate_dps=60.0),  # a step of 1.5 deg
    "aileron_deg": SurfaceLimits(min=-20.0, max=20.0, rate_dps=80.0),  # a step of 2 deg
    "rudder_deg": SurfaceLimits(min=-30.0, max=30.0),  # no rate limit: travel only
}
SOURCES = ("linear", "other")


def rate_name(surface: str) -> str:
    return surface.removesuffix("_deg") + "_rate_dps"


def live(
    ticks: np.ndarray,
    measured: dict[str, np.ndarray],
    predicted: dict[str, dict[str, np.ndarray]],
    starts: list[int],
    trims: list[dict[str, float]],
    noise: list[dict[str, PositionNoise]],
) -> list[Event]:
    """The live detection: reset at each segment's first tick, fed every tick, finished."""
    detection = Detection(
        LIMITS, {}, channels=[], sources=list(predicted), dt_s=DT_S, divergence_hold_s=0.25
    )
    events: list[Event] = []
    ends = [*starts[1:], ticks.size]
    for a, b, trim, n in zip(starts, ends, trims, noise, strict=True):
        detection.reset(trim, n)
        for i in range(a, b):
            at = {c: float(v[i]) for c, v in measured.items()}
            asked = {s: {c: float(v[i]) for c, v in per.items()} for s, per in predicted.items()}
            detection.surfaces(float(ticks[i]), at, asked, events)
        detection.finish(events)
    return events


def batch(
    ticks: np.ndarray,
    measured: dict[str, np.ndarray],
    predicted: dict[str, dict[str, np.ndarray]],
    starts: list[int],
    trims: list[dict[str, float]],
    noise: list[dict[str, PositionNoise]],
) -> list[Event]:
    found = surface_events(LIMITS, DT_S, ticks, measured, predicted, starts, trims, noise)
    return ordered(found, [], starts)


def same(a: list[Event], b: list[Event]) -> bool:
    return [e.to_dict() for e in a] == [e.to_dict() for e in b]


def flat(n: int, value: float = 0.0) -> np.ndarray:
    return np.full(n, value)


def case(
    measured: dict[str, np.ndarray],
    predicted: dict[str, dict[str, np.ndarray]] | None = None,
    starts: list[int] | None = None,
    noise: list[dict[str, PositionNoise]] | None = None,
    trim_deg: float = 0.0,
) -> tuple[list[Event], list[Event]]:
    n = next(iter(measured.values())).size
    ticks = np.round(50.0 + np.arange(n) * DT_S, 9)
    starts = starts or [0]
    trims = [{s: trim_deg * k for s in LIMITS} for k in range(len(starts))]
    noise = noise or [{} for _ in starts]
    predicted = predicted or {}
    args = (ticks, measured, predicted, starts, trims, noise)
    return live(*args), batch(*args)


def test_a_burst_of_exactly_two_differences_on_the_limit() -> None:
    """Two differences at the limit step open a saturation from the first's first sample to
    the second's last; one alone does not."""
    x = flat(40)
    x[10:] += 1.5  # one difference: no event
    x[20:] += 1.5
    x[21:] += 1.5  # two in a row: one event, 19 .. 21 (ticks)
    want, got = case({"elevator_deg": x})
    assert same(got, want)
    ((event,),) = [[e for e in got if e.kind == "rate_saturation"]]
    assert (event.t_start, event.t_end) == (50.0 + 19 * DT_S, 50.0 + 21 * DT_S)


def test_the_other_way_is_a_new_run_and_a_nan_a_break() -> None:
    steps = np.zeros(60)
    steps[5:8] = 1.5
    steps[8:11] = -1.5  # turned: the first run closes, a second opens
    steps[20:23] = 2.0
    steps[30:34] = -1.6
    x = np.cumsum(steps)
    x[32] = math.nan  # the fourth burst broken: two differences before, one after
    want, got = case({"elevator_deg": x, "aileron_deg": np.cumsum(steps * 1.4)})
    assert same(got, want)
    assert sum(e.kind == "rate_saturation" for e in got) >= 4


def test_differences_at_the_margin() -> None:
    """A segment's noise sets the threshold: two differences exactly at it are a saturation,
    just under it none; noise past the largest margin takes the detector away."""
    noise = PositionNoise(sigma=0.02, lsb=0.01)
    threshold = limit_step_threshold(60.0, DT_S, noise)
    assert threshold is not None
    under = float(np.nextafter(threshold, 0.0))
    x = flat(80)
    for first, d in ((10, threshold), (30, under), (60, 1.5)):
        x[first], x[first + 1 : first + 10] = d, 2.0 * d  # differences d and d, exactly
    assert np.diff(x)[[9, 10, 29, 30]].tolist() == [threshold, threshold, under, under]
    loud = {"elevator_deg": PositionNoise(sigma=0.2)}
    want, got = case({"elevator_deg": x}, starts=[0, 50], noise=[{"elevator_deg": noise}, loud])
    assert same(got, want)
    ((event,),) = [[e for e in got if e.kind == "rate_saturation"]]
    assert event.t_start == 50.0 + 9 * DT_S


def test_held_on_the_limit_across_an_initialize() -> None:
    """On the travel and bursting across a segment's first tick: each segment's detectors
    close at its end and start again."""
    x = flat(60)
    x[10:35] = 25.0
    rate = np.cumsum(np.where((np.arange(60) > 22) & (np.arange(60) < 28), 1.5, 0.0))
    predicted = {
        "linear": {
            "elevator_deg": np.where(x > 0, 27.0, 0.0),
            rate_name("elevator_deg"): np.where(rate > 0, 70.0, 0.0),
            "rudder_deg": flat(60),
        }
    }
    measured = {"elevator_deg": x, "aileron_deg": rate}
    for starts in ([0, 20], [0, 25], [0, 11, 12, 26, 59]):
        want, got = case(measured, predicted, starts=starts)
        assert same(got, want)
        assert any(e.kind == "demanded_travel" for e in got)


@pytest.mark.parametrize("seed", range(12))
def test_random_flights_are_the_live_detection(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = 1500
    measured: dict[str, np.ndarray] = {}
    for surface, lim in LIMITS.items():
        step = (lim.rate_dps or 40.0) * DT_S
        # runs of differences at, about and under the limit step, either way
        lengths = rng.integers(1, 6, size=n)
        size = rng.choice([0.0, 0.3, 0.97, 1.0, 1.0, 1.2], size=lengths.size)
        sign = rng.choice([-1.0, 1.0], size=lengths.size)
        d = np.repeat(size * sign * step, lengths)[:n]
        x = np.clip(np.cumsum(d) % 60.0 - 30.0, lim.min, lim.max) + rng.normal(0, 0.01, n)
        on = rng.random(n) < 0.08  # held on the travel now and then
        x[on] = np.where(rng.random(on.sum()) < 0.5, lim.max, lim.min)
        x[rng.random(n) < 0.01] = math.nan
        measured[surface] = x
    predicted = {
        source: {
            c: rng.normal(0.0, 1.0, n) * scale
            for surface, lim in LIMITS.items()
            for c, scale in ((surface, lim.max), (rate_name(surface), lim.rate_dps or 50.0))
        }
        for source in SOURCES
    }
    predicted["linear"]["elevator_deg"][rng.random(n) < 0.01] = math.nan
    starts = [0, *sorted(rng.choice(np.arange(1, n), size=10, replace=False).tolist())]
    if seed % 2:  # empty segments (an initialize on the last frame, one on the next)
        starts = sorted([*starts, starts[4], n])
    noise = [
        {s: PositionNoise(float(rng.choice([0.0, 0.01, 0.05, 0.3])), 0.01) for s in LIMITS}
        for _ in starts
    ]
    want, got = case(measured, predicted, starts=starts, noise=noise, trim_deg=0.7)
    assert same(got, want)
    kinds = {e.kind for e in want}
    assert {"rate_saturation", "position_limit", "demanded_rate", "demanded_travel"} <= kinds
