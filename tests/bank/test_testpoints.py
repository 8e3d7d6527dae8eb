"""Test-point cards: what parses, and a bad card refused with the test point and field named."""

import pytest

from overplot.bank.testpoints import parse_cards
from overplot.errors import CardError
from overplot.lti.card import SurfaceLimits, Tolerance

GOOD = """
[[testpoint]]
name = "TP1-M04-H00"
aircraft = "f16"
vt_fps = 502
alt_ft = 0
xcg = 0.35
axes = ["longitudinal", "lateral"]
drive = "surfaces"
dt_s = 0.025
[testpoint.tolerances]
q_dps = {abs = 2.0, rel = 0.10}
[testpoint.limits]
elevator_deg = {rate_dps = 60, min = -25, max = 25}
[testpoint.model_errors]
L_beta = 0.6

[[testpoint]]
name = "TP2"
aircraft = "jsbsim:f16"
mach = 0.6
alt_ft = 20000
"""


def test_a_good_card_parses() -> None:
    first, second = parse_cards(GOOD)
    assert first.name == "TP1-M04-H00" and first.aircraft == "f16"
    assert first.condition.vt_fps == 502.0 and first.condition.alt_ft == 0.0
    assert first.condition.xcg == 0.35 and first.condition.kind == "level"
    assert first.tolerances == {"q_dps": Tolerance(abs=2.0, rel=0.1)}
    assert first.limits == {"elevator_deg": SurfaceLimits(min=-25.0, max=25.0, rate_dps=60.0)}
    assert first.model_errors == {"L_beta": 0.6}
    # Defaults: both axes, surface-driven, the flight-control frame time of the X-29A.
    assert second.axes == ("longitudinal", "lateral") and second.drive == "surfaces"
    assert second.dt_s == 0.025 and second.condition.mach == 0.6


def replace(old: str, new: str) -> str:
    assert old in GOOD
    return GOOD.replace(old, new, 1)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("x = 1", "cards.toml: expected one or more \\[\\[testpoint\\]\\] tables"),
        ("[[testpoint]\n", "cards.toml: not valid TOML"),
        (replace("alt_ft = 0\n", ""), "cards.toml testpoint 'TP1-M04-H00' field 'alt_ft': missing"),
        (
            replace("alt_ft = 0", 'alt_ft = "low"'),
            "testpoint 'TP1-M04-H00' field 'alt_ft': expected a finite number, got 'low'",
        ),
        (
            replace("vt_fps = 502", "vt_fps = 502\nmach = 0.45"),
            "give exactly one of 'vt_fps' and 'mach'",
        ),
        (
            replace("vt_fps = 502", "vt_fps = -502"),
            "field 'vt_fps': expected a positive number, got -502",
        ),
        (
            replace('aircraft = "f16"', 'aircraft = "x29"'),
            "field 'aircraft': expected 'f16', 'demo', 'x29like' or 'jsbsim:NAME', got 'x29'",
        ),
        (
            replace('axes = ["longitudinal", "lateral"]', 'axes = ["vertical"]'),
            "field 'axes': expected names from",
        ),
        (
            replace('drive = "surfaces"', 'drive = "pedals"'),
            "field 'drive': expected one of \\['stick', 'surfaces'\\]",
        ),
        (
            replace("q_dps = {abs", "Q = {abs"),
            "field 'tolerances.Q': channel name 'Q' is not lower snake case",
        ),
        (
            replace("min = -25, max = 25", "min = 25, max = -25"),
            "field 'limits.elevator_deg': expected min < max",
        ),
        (
            replace("L_beta = 0.6", 'L_beta = "half"'),
            "field 'model_errors.L_beta': expected a finite scale factor",
        ),
        (
            replace("dt_s = 0.025", "dt_s = 0.025\nweight = 3"),
            "cards.toml testpoint #1 unknown field 'weight'",
        ),
        (
            replace('name = "TP1-M04-H00"', 'name = "../../x"'),
            "cards.toml testpoint #1 field 'name': expected a test-point name of letters, "
            "digits, '\\.', '_', '-' and '\\+'.*, got '\\.\\./\\.\\./x'",
        ),
        (
            replace('name = "TP1-M04-H00"', 'name = "/tmp/x"'),
            "testpoint #1 field 'name': expected a test-point name of .*, got '/tmp/x'",
        ),
        (
            replace('name = "TP1-M04-H00"', 'name = ".hidden"'),
            "testpoint #1 field 'name': expected a test-point name",
        ),
        (
            replace('name = "TP2"', 'name = "TP1-M04-H00"'),
            "test point names must be unique, 'TP1-M04-H00' appears twice",
        ),
    ],
)
def test_bad_cards_are_refused_naming_the_field(text: str, message: str) -> None:
    with pytest.raises(CardError, match=message) as info:
        parse_cards(text, source="cards.toml")
    assert "\n" not in str(info.value)
