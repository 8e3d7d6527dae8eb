"""Rate saturation from the position differences: short bursts found, timed to a sample,
against the simulator's truth; none from quantization and noise."""

import math

import numpy as np
import pytest

from overplot.channels import Schema
from overplot.compare.detectors import Event
from overplot.compare.rates import SlopeEstimator
from overplot.compare.replay import replay
from overplot.compare.saturation import (
    MIN_RATE_MARGIN,
    RATE_NOISE_K,
    BurstDetector,
    PositionNoise,
    limit_step_threshold,
)
from overplot.lti.card import ModelCard, SurfaceLimits
from overplot.sim.measurement import FLIGHT_TEST_INSTRUMENTATION
from overplot.sim.pilot import script
from overplot.sim.run import Flight, fly
from overplot.telemetry.frame import Frame

DT_S = 0.025  # the demo's 40 Hz
FINE_S = DT_S / 10  # the simulator's fine step: the truth's own resolution
LIMITS = SurfaceLimits(min=-25.0, max=25.0, rate_dps=60.0)
ELEVATOR = FLIGHT_TEST_INSTRUMENTATION["elevator_deg"]


def frames_of(flight: Flight) -> list[Frame]:
    schema = Schema.of(flight.channels)
    return [Frame(t, schema, np.array([v[c] for c in schema.names])) for t, v in flight.frames]


def measured(truth: np.ndarray, seed: int) -> np.ndarray:
    """The demo's instrumentation of an elevator position: white noise, then quantization."""
    rng = np.random.default_rng(seed)
    noisy = truth + ELEVATOR.noise * rng.standard_normal(truth.size)
    return np.round(noisy / ELEVATOR.lsb) * ELEVATOR.lsb


def bursts(x: np.ndarray, noise: PositionNoise, limits: SurfaceLimits = LIMITS) -> list[Event]:
    assert limits.rate_dps is not None
    threshold = limit_step_threshold(limits.rate_dps, DT_S, noise)
    assert threshold is not None
    detector = BurstDetector("elevator_deg", limits, threshold=threshold, dt_s=DT_S)
    opened = []  # each event once, as it opens (it is closed in place later)
    for k, v in enumerate(x):
        if (event := detector.update(k * DT_S, float(v))) is not None and event.t_end is None:
            opened.append(event)
    detector.finish()
    return opened


def test_the_margin_is_the_quantization_and_k_sigmas_of_a_difference() -> None:
    noise = PositionNoise(sigma=0.01, lsb=0.01)
    step = 60.0 * DT_S
    expected = step - (0.01 + RATE_NOISE_K * math.sqrt(2.0) * 0.01)
    assert limit_step_threshold(60.0, DT_S, noise) == pytest.approx(expected)
    # Exact data: the card's nominal limit still leaves a small margin.
    assert limit_step_threshold(60.0, DT_S, PositionNoise()) == pytest.approx(
        step * (1 - MIN_RATE_MARGIN)
    )
    # A limit step within the noise: no rate saturation can be told from it.
    assert limit_step_threshold(1.0, DT_S, noise) is None


def test_the_noise_is_measured_on_quiet_quantized_samples() -> None:
    x = measured(np.full(4000, 3.217), seed=5)
    noise = PositionNoise.of(x.tolist())
    # white noise plus the quantization's uniform error, lsb^2 / 12
    sigma = math.hypot(ELEVATOR.noise, ELEVATOR.lsb / math.sqrt(12.0))
    assert noise.sigma == pytest.approx(sigma, rel=0.1)
    assert noise.lsb == pytest.approx(ELEVATOR.lsb)


@pytest.mark.parametrize("differences", [3, 4])
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_three_samples_exactly_at_the_limit_are_found_which_the_smoothed_slope_misses(
    differences: int, seed: int
) -> None:
    # The JSBSim case of issue 16: the position moving exactly at the limit for 75 (and
    # 92) ms, three (four) differences at 40 Hz, from rest and back to rest.
    step = 60.0 * DT_S
    lead, k0 = 200, 200
    truth = np.full(lead + differences + 100, 1.0)
    truth[k0 + 1 : k0 + 1 + differences] += step * np.arange(1, differences + 1)
    truth[k0 + 1 + differences :] = truth[k0 + differences]
    x = measured(truth, seed)
    noise = PositionNoise.of(x[:20].tolist())  # a trim window's half second
    (event,) = bursts(x, noise)
    assert event.t_start == pytest.approx(k0 * DT_S)
    assert event.t_end == pytest.approx((k0 + differences) * DT_S)
    if differences == 3:
        # The old rule (the 5-sample slope within 10 % of the limit) never saw it.
        slope = SlopeEstimator(dt_s=DT_S)
        peak = max(abs(r) for v in x if math.isfinite(r := slope.update(float(v))))
        assert peak < 0.9 * 60.0


def test_two_quiet_hours_of_quantized_noisy_positions_raise_no_saturation() -> None:
    t = np.arange(round(2 * 3600 / DT_S)) * DT_S
    # the surface wandering as a flight-control system holds trim in light turbulence
    truth = 1.5 + 0.8 * np.sin(2 * math.pi * 0.3 * t) + 0.3 * np.sin(2 * math.pi * 1.7 * t)
    x = measured(truth, seed=9)
    noise = PositionNoise.of(measured(np.full(20, 1.5), seed=10).tolist())
    assert bursts(x, noise) == []


@pytest.fixture(scope="module", params=[("short-raps", 21), ("long-rap", 22), ("short-raps", 23)])
def flown(request: pytest.FixtureRequest, demo_cards_true: dict[str, ModelCard]):
    name, seed = request.param
    flight = fly(script(name), seed=seed)
    return flight, replay(frames_of(flight), demo_cards_true)


def test_each_burst_is_found_within_a_sample_of_the_truth_and_none_elsewhere(flown) -> None:
    flight, run = flown
    truth = [
        (s["t_start"], s["t_end"])
        for s in flight.truth["limits"]
        if s["kind"] == "rate" and s["surface"] == "elevator_deg"
    ]
    # The truth is kept at fine steps: an interval's end is within a fine step after it.
    seen = [(t0 - FINE_S, t1 + FINE_S) for t0, t1 in truth]
    found = [e for e in run.session.events if e.kind == "rate_saturation"]
    long_enough = [s for s in seen if s[1] - s[0] >= 2 * DT_S]
    assert long_enough and len(found) == len(long_enough)
    assert {e.channel for e in found} == {"elevator_deg"}
    for (t0, t1), event in zip(long_enough, found, strict=True):
        assert t0 - DT_S - 1e-9 <= event.t_start <= t0 + DT_S + 1e-9
        assert event.t_end is not None
        assert t1 - DT_S - 1e-9 <= event.t_end <= t1 + DT_S + 1e-9
    # the scripts do what they say: bursts of 50 to 100 ms, or one of 300 ms
    durations = [t1 - t0 for t0, t1 in truth if t1 - t0 >= 2 * DT_S]
    if flight.truth["script"] == "short-raps":
        assert len(durations) == 2 and all(0.05 <= d <= 0.1 + FINE_S + 1e-9 for d in durations)
    else:
        assert durations == [pytest.approx(0.3, abs=FINE_S)]
