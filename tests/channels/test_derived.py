"""The derived channels' expressions: the whitelist, the unit algebra, the values against
hand-computed ones."""

from __future__ import annotations

import math

import numpy as np
import pytest

from overplot.derived import DerivedError, parse
from overplot.units import DIMENSIONS, UNITS

CHANNELS = ("nz_g", "q_dps", "vt_fps", "alpha_deg", "theta_deg", "beta_rad", "qbar_psf", "mach")


def test_nz_minus_one_is_in_g_and_evaluates_by_hand() -> None:
    derived = parse("nz_minus_1_g", "nz_g - 1", CHANNELS)
    assert derived.reads == ("nz_g",)
    assert derived.evaluate({"nz_g": 1.25}) == pytest.approx(0.25)
    column = derived.evaluate({"nz_g": np.array([0.5, 1.0, 3.0])})
    np.testing.assert_allclose(column, [-0.5, 0.0, 2.0])


def test_a_rate_times_a_speed_is_a_load_factor() -> None:
    # q (deg/s) * V (ft/s) is an acceleration; 1843 = 57.2958 * 32.174 makes it g
    derived = parse("nz_q_g", "q_dps * vt_fps / 1843", CHANNELS)
    assert derived.evaluate({"q_dps": 10.0, "vt_fps": 600.0}) == pytest.approx(6000 / 1843)


def test_flight_path_angle_and_powers() -> None:
    gamma = parse("gamma_deg", "theta_deg - alpha_deg", CHANNELS)
    assert gamma.evaluate({"theta_deg": 5.0, "alpha_deg": 3.5}) == pytest.approx(1.5)
    speed = parse("v_fps", "sqrt(vt_fps ** 2)", CHANNELS)
    assert speed.evaluate({"vt_fps": -700.0}) == pytest.approx(700.0)
    assert parse("a_deg", "abs(-alpha_deg)", CHANNELS).evaluate({"alpha_deg": -2.0}) == 2.0


def test_a_missing_value_and_a_division_by_zero_are_nan_and_inf() -> None:
    derived = parse("x_g", "nz_g / (mach - mach)", CHANNELS)
    assert math.isinf(derived.evaluate({"nz_g": 1.0, "mach": 0.6}))
    assert math.isnan(parse("y_g", "nz_g - 1", CHANNELS).evaluate({}))


def test_an_unknown_channel_is_named() -> None:
    with pytest.raises(DerivedError, match=r"unknown channel 'nx_g'"):
        parse("x_g", "nx_g - 1", CHANNELS)


@pytest.mark.parametrize(
    ("expression", "words"),
    [
        ("alpha_deg + q_dps", "cannot add dps to deg"),
        ("alpha_deg - beta_rad", "cannot subtract rad from deg"),
        ("nz_g + alpha_deg", "cannot add deg to g"),
    ],
)
def test_a_sum_of_different_units_is_refused(expression: str, words: str) -> None:
    with pytest.raises(DerivedError, match=words):
        parse("x_deg", expression, CHANNELS)


@pytest.mark.parametrize(
    ("name", "expression"),
    [
        ("x_dps", "nz_g - 1"),  # the expression is in g
        ("x_rad", "theta_deg - alpha_deg"),  # the right dimension, the wrong scale: deg
        ("x_deg", "q_dps * vt_fps / 1843"),  # an acceleration, not an angle
        ("x_psf", "qbar_psf * mach * alpha_deg / alpha_deg / vt_fps"),
    ],
)
def test_a_stated_unit_that_does_not_follow_is_refused(name: str, expression: str) -> None:
    with pytest.raises(DerivedError, match=rf"'{name}' states its unit as"):
        parse(name, expression, CHANNELS)


@pytest.mark.parametrize(
    "expression",
    [
        "__import__('os')",
        "__import__('os').system('true')",
        "nz_g.real",
        "[nz_g][0]",
        "(lambda: 1)()",
        "'a' * 3",
        "nz_g if True else 0",
        "exp(nz_g)",
        "nz_g ** nz_g",
        "nz_g ** 0.5",
    ],
)
def test_only_arithmetic_is_allowed(expression: str) -> None:
    with pytest.raises(DerivedError):
        parse("x_g", expression, CHANNELS)


def test_the_name_follows_the_channel_rule_and_is_new() -> None:
    with pytest.raises(DerivedError, match="lower snake case"):
        parse("Nz-1", "nz_g - 1", CHANNELS)
    with pytest.raises(DerivedError, match="no known unit suffix"):
        parse("nz_minus_1", "nz_g - 1", CHANNELS)
    with pytest.raises(DerivedError, match="is a channel already"):
        parse("nz_g", "nz_g - 1", CHANNELS)
    with pytest.raises(DerivedError, match="reads no channel"):
        parse("one_g", "1 + 1", CHANNELS)
    with pytest.raises(DerivedError, match="over 200|nested too deeply"):
        parse("x_g", "(" * 150 + "nz_g" + ")" * 150, CHANNELS)


def test_every_unit_has_a_dimension() -> None:
    assert {u.quantity for u in UNITS.values()} <= set(DIMENSIONS)
