"""Verdicts judged against the measured noise, from truth no one tuned to: the demo
simulator flies (its instrumentation's noise and spikes seeded, ``sim/measurement.py``), and
the verdicts and noise estimates are held against what it flew and what noise it put in."""

from __future__ import annotations

import copy
import math
from dataclasses import replace

import numpy as np
import pytest

from overplot.channels import Schema
from overplot.compare.detectors import DIVERGENCE_HOLD_S, ToleranceBand
from overplot.compare.metrics import AGREES, DISAGREES, NOT_EXCITED, agreement
from overplot.compare.noise import BAND_NOISE_SIGMA, noise_rms
from overplot.compare.replay import EngineRun, make_session, replay
from overplot.lti.card import ModelCard, Tolerance
from overplot.sim.measurement import FLIGHT_TEST_INSTRUMENTATION, ChannelNoise, Instrumentation
from overplot.sim.pilot import Input, Script, script
from overplot.sim.run import Flight, fly
from overplot.telemetry.frame import Frame

LATERAL = ("beta_deg", "p_dps", "r_dps", "phi_deg", "ny_g")
PITCH = ("alpha_deg", "q_dps", "nz_g")


def frames_of(flight: Flight) -> list[Frame]:
    schema = Schema.of(flight.channels)
    return [Frame(t, schema, np.array([v[c] for c in schema.names])) for t, v in flight.frames]


def measured_again(truth: Flight, channels: dict[str, ChannelNoise], seed: int) -> Flight:
    """The flight ``truth`` (flown uninstrumented) measured by other instruments."""
    instruments = Instrumentation(channels=channels, seed=seed)
    flight = copy.copy(truth)
    flight.frames = [(t, instruments.measure(t, v)) for t, v in truth.frames]
    return flight


def sigma_of(channel: str) -> float:
    """The noise the simulator puts on ``channel``: its rms noise and its quantization's."""
    model = FLIGHT_TEST_INSTRUMENTATION[channel]
    return math.hypot(model.noise, model.lsb / math.sqrt(12.0))


def relative_sd(samples: int) -> float:
    """The relative standard deviation of ``noise_rms`` on white Gaussian noise of
    ``samples`` samples: the mean square of the second differences has the variance
    ``2 sigma_d^4 / N * sum_k rho_k^2`` (their correlations 1, -2/3, 1/6 at lags 0, 1, 2:
    the sum 1 + 2 (4/9 + 1/36) = 35/18), and the rms half its relative deviation."""
    return 0.5 * math.sqrt(2.0 * 35.0 / 18.0 / (samples - 2))


@pytest.fixture(scope="module")
def fig6_run(demo_cards_true: dict[str, ModelCard]) -> EngineRun:
    return replay(frames_of(fly(script("x29-fig6"), seed=31)), demo_cards_true)


@pytest.fixture(scope="module")
def fig7_flight() -> Flight:
    return fly(script("x29-fig7"), seed=32)


def linear(run: EngineRun, maneuver: int) -> dict[str, dict[str, object]]:
    found: dict[str, dict[str, object]] = run.metrics["maneuvers"][maneuver]["sources"]["linear"]
    return found


def test_a_pitch_maneuver_leaves_the_lateral_channels_not_excited(fig6_run: EngineRun) -> None:
    for number in range(len(fig6_run.metrics["maneuvers"])):
        scores = linear(fig6_run, number)
        for channel in LATERAL:
            assert scores[channel]["verdict"] == NOT_EXCITED, (number, channel)
            assert scores[channel]["excited"] is False
            # Nothing judged, nothing printed as if it were.
            assert scores[channel]["tic"] is None and scores[channel]["within_tolerance"] is None
    doublets = linear(fig6_run, 0)
    for channel in PITCH:
        assert doublets[channel]["verdict"] == AGREES and doublets[channel]["excited"] is True
        assert doublets[channel]["tic"] is not None
    # And in the run's summary, every channel carries its verdict and noise.
    for figures in fig6_run.metrics["channels"].values():
        assert {"noise_rms", "excited", "verdict", "spikes_excluded"} <= set(figures)


def test_the_wrong_card_disagrees_and_the_right_one_agrees(
    fig7_flight: Flight, demo_cards: dict[str, ModelCard], demo_cards_true: dict[str, ModelCard]
) -> None:
    frames = frames_of(fig7_flight)
    wrong = replay(frames, demo_cards)
    right = replay(frames, demo_cards_true)
    for channel in LATERAL:  # the card's errors: L_beta x0.5, N_beta x0.6, N_r x1.6
        assert linear(wrong, 0)[channel]["verdict"] == DISAGREES, channel
        assert linear(right, 0)[channel]["verdict"] == AGREES, channel
    for channel in ("alpha_deg", "q_dps"):  # the lateral maneuver does not move them
        assert linear(right, 0)[channel]["verdict"] == NOT_EXCITED


def test_a_divergence_is_found_on_the_wrong_card_within_the_hold_time(
    fig7_flight: Flight, demo_cards: dict[str, ModelCard], demo_cards_true: dict[str, ModelCard]
) -> None:
    """The wrong card's roll rate leaves the band at the lateral stick pulse; the band widened
    by the noise does not hide it: the divergence opens within the hold time of the first
    tick its residual is outside the band the card alone gives, by more than the noise."""
    frames = frames_of(fig7_flight)
    run = replay(frames, demo_cards)
    found = [e for e in run.session.events if e.kind == "divergence" and e.channel == "p_dps"]
    assert found
    band = demo_cards["lateral"].tolerances["p_dps"]
    noise = sigma_of("p_dps")
    first = None
    peak = 0.0
    for p in run.paired:  # where the residual first passed the card's band plus 4 noise sigmas
        if not p.maneuver or "p_dps" not in p.flight:
            continue
        peak = max(peak, abs(p.flight["p_dps"]))
        width = max(band.abs, band.rel * peak) + (BAND_NOISE_SIGMA + 1.0) * noise
        if abs(p.flight["p_dps"] - p.predicted["linear"]["p_dps"]) > width:
            first = p.t_s
            break
    assert first is not None
    assert found[0].t_start <= first + DIVERGENCE_HOLD_S + 1e-9
    # The right card's prediction: no divergence at all, spikes and noise notwithstanding.
    right = replay(frames, demo_cards_true)
    assert not [e for e in right.session.events if e.kind == "divergence"]


def test_a_small_yaw_response_in_gyro_noise_agrees_though_u_is_large(
    demo_cards_true: dict[str, ModelCard],
) -> None:
    """The issue's case: 0.1 deg/s of rate-gyro noise, a small yaw response (a pedal pulse of
    0.1 in): r's residual is the noise itself, U is large, and r agrees."""
    plan = Script(
        "small-yaw", "a small pedal pulse", 10.0, (Input("pulse", "pedal_in", 2.0, 0.1, 0.5),)
    )
    truth = fly(plan, seed=5, instrumented=False)
    gyro = {**FLIGHT_TEST_INSTRUMENTATION, "r_dps": ChannelNoise(noise=0.1)}
    run = replay(frames_of(measured_again(truth, gyro, seed=41)), demo_cards_true)
    (maneuver,) = run.metrics["maneuvers"]
    r = maneuver["sources"]["linear"]["r_dps"]
    assert r["excited"] and r["verdict"] == AGREES
    assert r["tic"] > 0.15  # Theil's U alone would read a poor match
    frames = sum(1 for p in run.paired if p.maneuver == maneuver["number"])
    assert r["noise_rms"] == pytest.approx(0.1, rel=4 * relative_sd(frames))
    # The residual is the noise: its rms is the gyro's within 4 standard deviations.
    assert r["rms"] == pytest.approx(0.1, rel=4 / math.sqrt(2 * frames))


def test_a_spike_planted_in_beta_never_turns_its_verdict_and_is_counted(
    fig7_flight: Flight, demo_cards_true: dict[str, ModelCard]
) -> None:
    clean = replay(frames_of(fig7_flight), demo_cards_true)
    spiked = copy.copy(fig7_flight)
    at = next(k for k, (t, _) in enumerate(fig7_flight.frames) if t >= 6.0)  # mid-maneuver
    spiked.frames = list(fig7_flight.frames)
    t, values = spiked.frames[at]
    spiked.frames[at] = (t, {**values, "beta_deg": values["beta_deg"] + 3.0})
    run = replay(frames_of(spiked), demo_cards_true)
    before, after = linear(clean, 0)["beta_deg"], linear(run, 0)["beta_deg"]
    assert after["verdict"] == before["verdict"] == AGREES
    assert after["spikes_excluded"] == before["spikes_excluded"] + 1
    assert not [e for e in run.session.events if e.kind == "divergence"]


def test_the_noise_estimates_are_the_noise_the_simulator_put_in(
    demo_cards_true: dict[str, ModelCard],
) -> None:
    """From the trim window (4 s of the simulator's trim before the doublets, so the
    estimate's own scatter is small) and from the residual over the doublets, each within
    four of its standard deviations (``relative_sd``) of the instrumentation's sigma."""
    frames = frames_of(fly(script("x29-fig6"), seed=33))
    session = make_session(demo_cards_true)
    for frame in (f for f in frames if f.t_s <= 4.5):
        session.process(frame)
    session.initialize(4.5, window_s=4.0)  # the doublets start at 5 s
    in_trim = sum(1 for f in frames if 0.5 - 1e-9 <= f.t_s <= 4.5 + 1e-9)
    run = replay(frames, demo_cards_true)
    doublets = linear(run, 0)
    n_doublets = sum(1 for p in run.paired if p.maneuver == 1)
    for channel in ("alpha_deg", "q_dps", "nz_g", "beta_deg", "p_dps", "r_dps", "phi_deg"):
        sigma = sigma_of(channel)
        assert session.noise[channel] == pytest.approx(sigma, rel=4 * relative_sd(in_trim)), channel
        assert doublets[channel]["noise_rms"] == pytest.approx(
            sigma, rel=4 * relative_sd(n_doublets)
        ), channel


def test_noise_rms_closed_form_on_white_noise_a_drift_and_spikes() -> None:
    """White noise of sigma 0.1 on a slow drift and a 1 Hz sine, with 1 % of its samples
    spiked by 3: the estimate is the sigma within 4 standard deviations (``relative_sd``)."""
    rng = np.random.default_rng(3)
    t = np.arange(20_000) * 0.025
    trace = 0.05 * t + np.sin(2 * np.pi * t) + 0.1 * rng.standard_normal(t.size)
    trace[rng.choice(t.size, 200, replace=False)] += 3.0
    assert noise_rms(trace) == pytest.approx(0.1, rel=4 * relative_sd(t.size) + 0.01)


def test_the_band_is_widened_by_the_noise_root_sum_square() -> None:
    """A residual of pure noise larger than the card's band agrees once the band is widened;
    a constant error outside it disagrees."""
    rng = np.random.default_rng(4)
    t = np.arange(800) * 0.025
    truth = 2.0 * np.sin(2 * np.pi * 0.5 * t)
    measured = truth + 0.2 * rng.standard_normal(t.size)
    quiet = agreement(measured, truth, dt_s=0.025, tolerance=Tolerance(abs=0.1))
    assert quiet.verdict == AGREES
    assert quiet.tolerance == pytest.approx(math.hypot(0.1, BAND_NOISE_SIGMA * quiet.noise_rms))
    off = agreement(measured, truth + 1.0, dt_s=0.025, tolerance=Tolerance(abs=0.1))
    assert off.verdict == DISAGREES and off.within_tolerance is False


def test_noise_wider_than_the_card_band_is_no_divergence(
    demo_cards_true: dict[str, ModelCard],
) -> None:
    """Trimmed flight measured with the simulator's noise, against a card whose pitch-rate
    band (0.02 deg/s) is narrower than the gyro's noise (0.05): the band widened by the noise
    measured at initialize raises no divergence (the card's band alone raised one within a
    second); the live band is the widened one and the paired frame carries it."""
    frames = [f for f in frames_of(fly(script("x29-fig6"), seed=34)) if f.t_s < 4.9]
    tight = {
        axis: replace(card, tolerances={**card.tolerances, "q_dps": Tolerance(abs=0.02)})
        for axis, card in demo_cards_true.items()
    }
    run = replay(frames, tight, init_at_s=1.0)
    assert run.paired and not [e for e in run.session.events if e.kind == "divergence"]
    noise = run.session.noise["q_dps"]
    assert noise > 0.02
    for p in run.paired:
        assert p.bands["q_dps"] == pytest.approx(math.hypot(0.02, BAND_NOISE_SIGMA * noise))


def test_the_live_band_is_the_card_band_widened_by_the_noise() -> None:
    band = ToleranceBand(Tolerance(abs=0.5, rel=0.1), noise=0.2)
    assert band.width(2.0) == pytest.approx(math.hypot(0.5, 0.6))
    assert band.width(10.0) == pytest.approx(math.hypot(1.0, 0.6))
    assert ToleranceBand(Tolerance(abs=0.5)).width(1.0) == 0.5  # no estimate: the card's own
