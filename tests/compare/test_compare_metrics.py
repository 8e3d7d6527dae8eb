"""Agreement metrics, slopes, detectors and the maneuver lifecycle against closed forms."""

import math

import numpy as np
import pytest

from overplot.compare.detectors import SpanDetector, ToleranceBand
from overplot.compare.maneuver import ManeuverState, ManeuverTracker
from overplot.compare.metrics import agreement, best_lag_s, theil
from overplot.compare.rates import SlopeEstimator
from overplot.lti.card import Tolerance

T = np.arange(0, 10, 0.025)
Y = np.sin(2 * np.pi * 0.4 * T) * np.exp(-0.1 * T)


def test_theil_closed_forms() -> None:
    assert theil(Y, Y)[0] == 0.0
    assert theil(Y, -Y)[0] == pytest.approx(1.0)  # opposite: no agreement
    assert theil(Y, np.zeros_like(Y))[0] == pytest.approx(1.0)
    _, bias, variance, covariance = theil(Y, 0.5 * Y + 0.1)
    assert bias + variance + covariance == pytest.approx(1.0)


def test_a_pure_offset_is_all_bias_and_a_pure_scale_is_all_variance() -> None:
    _, bias, variance, covariance = theil(Y + 0.3, Y)
    assert (bias, variance, covariance) == pytest.approx((1.0, 0.0, 0.0), abs=1e-12)
    centred = Y - Y.mean()
    _, bias, variance, covariance = theil(2.0 * centred, centred)
    assert (bias, variance, covariance) == pytest.approx((0.0, 1.0, 0.0), abs=1e-12)


@pytest.mark.parametrize("shift", [-6, -1, 0, 3, 8])
def test_best_lag_recovers_a_known_shift(shift: int) -> None:
    flight = np.roll(Y, shift)  # the flight late by `shift` frames when shift > 0
    assert best_lag_s(flight[20:-20], Y[20:-20], 0.025) == pytest.approx(shift * 0.025)


def test_tolerance_uses_the_less_restrictive_of_abs_and_rel_of_the_maneuver_peak() -> None:
    measured = 10.0 * Y
    result = agreement(measured, measured + 0.8, dt_s=0.025, tolerance=Tolerance(abs=0.5, rel=0.1))
    assert result.tolerance == pytest.approx(0.1 * np.max(np.abs(measured)))
    assert result.within_tolerance and result.max_abs == pytest.approx(0.8)
    tight = agreement(measured, measured + 0.8, dt_s=0.025, tolerance=Tolerance(abs=0.5))
    assert not tight.within_tolerance and tight.longest_outside_s == pytest.approx(10.0)


def test_an_isolated_spike_is_not_out_of_tolerance() -> None:
    spiked = Y.copy()
    spiked[100] += 5.0
    result = agreement(spiked, Y, dt_s=0.025, tolerance=Tolerance(abs=0.5))
    # Excluded before anything is scored, and counted.
    assert result.spikes_excluded == 1 and result.frames == Y.size - 1
    assert result.max_abs == 0.0 and result.within_tolerance and result.verdict == "agrees"


def test_slope_is_exact_on_a_ramp_and_dated_at_the_window_centre() -> None:
    estimator = SlopeEstimator(dt_s=0.025, window=5)
    slopes = [estimator.update(3.0 + 60.0 * t) for t in T[:10]]
    assert all(math.isnan(s) for s in slopes[:4])
    assert slopes[4:] == pytest.approx([60.0] * 6)
    assert estimator.delay_s == pytest.approx(0.05)


def test_slope_noise_is_the_least_squares_figure() -> None:
    rng = np.random.default_rng(0)
    estimator = SlopeEstimator(dt_s=0.025, window=5)
    slopes = np.array([estimator.update(v) for v in rng.normal(0, 0.01, 20000)])[4:]
    assert np.std(slopes) == pytest.approx(0.01 * math.sqrt(12 / (5**3 - 5)) / 0.025, rel=0.03)


def test_span_detector_holds_bridges_and_backdates() -> None:
    detector = SpanDetector("x", "c", hold_s=0.05, bridge_s=0.05)
    events = []
    for k, active in enumerate([0, 1, 1, 1, 0, 1, 1, 0, 0, 0, 0, 1, 0, 0, 0]):
        event = detector.update(k * 0.025, bool(active))
        if event:
            events.append((event.t_start, event.t_end))
    # Frames 1-6 with a one-frame gap are one event, opened at frame 3, closed at frame 6;
    # the lone frame 11 never lasts the hold time.
    assert events == [(0.025, None), pytest.approx((0.025, 0.15))]


def test_tolerance_band_grows_with_the_maneuver_peak() -> None:
    band = ToleranceBand(Tolerance(abs=2.0, rel=0.1))
    assert band.width(5.0) == 2.0
    assert band.width(-40.0) == pytest.approx(4.0)
    assert band.width(1.0) == pytest.approx(4.0)  # the peak so far
    band.reset()
    assert band.width(1.0) == 2.0


def test_maneuver_lifecycle() -> None:
    tracker = ManeuverTracker(quiet_s=1.0)
    assert tracker.update(0.0, {"stick_pitch_in": 1.0}) == (None, None)  # not armed
    assert tracker.arm(0.5) is None  # nothing was in progress
    assert tracker.state is ManeuverState.ARMED
    started, _ = tracker.update(1.0, {"stick_pitch_in": 0.5})
    assert started is not None and started.number == 1 and tracker.state is ManeuverState.ACTIVE
    assert tracker.update(1.5, {"stick_pitch_in": 0.0}) == (None, None)
    _, finished = tracker.update(2.0, {"stick_pitch_in": 0.0})
    assert finished is not None and finished.t_end == 2.0 and finished.halted_by == "quiet"
    started, _ = tracker.update(3.0, {"pedal_in": -0.3})
    assert started is not None and started.number == 2
    stopped = tracker.halt(3.2)
    assert (
        stopped is not None
        and stopped.halted_by == "operator"
        and tracker.state is ManeuverState.ARMED
    )
