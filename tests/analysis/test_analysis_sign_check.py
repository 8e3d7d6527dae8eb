"""The surfaces' sign and scale check: its regression against a closed form, its verdicts."""

import math

import numpy as np
import pytest

from overplot.analysis.sign_check import (
    AGREE_FACTOR,
    AXES,
    UNIT_FACTOR,
    check_surfaces,
    control_derivative,
    verdict,
)

L_P = -2.0  # 1/s
L_DA = -0.5  # rad/s^2 per deg


def first_order_roll(
    dt_s: float = 0.025, seconds: float = 8.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``p_dot = L_p p + L_da da`` with a smooth doublet ``da = A sin(2 pi t / T)`` over one
    period, solved in closed form (the convolution of a sine with the first-order kernel)."""
    t = np.arange(0.0, seconds, dt_s)
    amplitude_deg, period_s, start_s = 3.0, 2.0, 1.0
    w = 2 * math.pi / period_s
    tau = t - start_s
    on = (tau >= 0) & (tau <= period_s)
    da = np.where(on, amplitude_deg * np.sin(w * np.clip(tau, 0, None)), 0.0)

    def response(s: np.ndarray) -> np.ndarray:
        # p(s) for a sine input begun at s = 0: the particular and the decaying parts
        g = L_DA * amplitude_deg / (L_P**2 + w**2)
        return g * (-L_P * np.sin(w * s) - w * np.cos(w * s) + w * np.exp(L_P * s))

    p = np.where(tau < 0, 0.0, response(np.clip(tau, 0, None)))
    after = tau > period_s
    p[after] = response(np.array(period_s)) * np.exp(L_P * (tau[after] - period_s))
    return t, p, da


def test_the_regression_recovers_a_first_order_roll() -> None:
    t, p_radps, da = first_order_roll()
    fit = control_derivative(t, p_radps, da, {"p_dps": p_radps}, [(0.0, t[-1])])
    assert fit.estimate == pytest.approx(L_DA, rel=0.01)
    assert fit.sigma < 0.01 * abs(L_DA)


def test_the_damping_term_keeps_the_control_term_unbiased() -> None:
    """Without p as a regressor, the damping would leak into L_da (the reason for it)."""
    t, p_radps, da = first_order_roll()
    alone = control_derivative(t, p_radps, da, {}, [(0.0, t[-1])])
    assert abs(alone.estimate - L_DA) > 0.1 * abs(L_DA)


def _channels(sign: float, unit: float) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    t, p_radps, da = first_order_roll()
    return t, {"p_dps": np.degrees(p_radps), "aileron_deg": sign * da * unit}


@pytest.mark.parametrize(
    ("sign", "unit", "kind"),
    [(1.0, 1.0, "agrees"), (-1.0, 1.0, "sign"), (1.0, math.radians(1.0), "unit"),
     (1.0, 0.1, "power")],
)  # fmt: skip
def test_each_verdict_from_the_flight_against_the_card(sign: float, unit: float, kind: str) -> None:
    t, channels = _channels(sign, unit)
    (check,) = check_surfaces(t, channels, {"L_da": L_DA}, [(0.0, t[-1])])
    assert check.kind == kind
    assert check.ratio == pytest.approx(1 / (sign * unit), rel=0.02)
    if kind == "sign":
        assert (
            check.line == "aileron_deg: the flight rolls the other way than the model: scale = -1"
        )
    if kind == "unit":
        assert 'from_unit = "rad" is missing' in check.line


def test_a_surface_that_never_moved_is_not_excited() -> None:
    t, channels = _channels(1.0, 1.0)
    channels["aileron_deg"] = np.zeros_like(t)
    (check,) = check_surfaces(t, channels, {"L_da": L_DA}, [(0.0, t[-1])])
    assert check.kind == "not_excited" and check.line.startswith("aileron_deg: not excited")


def test_the_verdict_bands() -> None:
    roll = AXES[0]
    assert verdict(roll, AGREE_FACTOR * 0.99, 1.0, 1.0).kind == "agrees"
    assert verdict(roll, AGREE_FACTOR * 1.01, 1.0, 1.0).kind == "power"
    assert verdict(roll, 1 / UNIT_FACTOR, 1.0, 1.0).kind == "unit"
    assert "wrong" in verdict(roll, 1 / UNIT_FACTOR, 1.0, 1.0).line
    both = verdict(roll, -UNIT_FACTOR, 1.0, 1.0)
    assert both.kind == "unit" and both.line.endswith("scale = -1")
    assert "control power is 10 x" in verdict(roll, 10.0, 1.0, 1.0).line
    # Another aircraft's card (a first guess) differs in size, never in a primary control's
    # sign: an opposite sign is the map's however large the difference in size.
    far = verdict(roll, -0.113, 1.0, 1.0)
    assert far.kind == "sign" and "scale = -1" in far.line and "0.113 x" in far.line
