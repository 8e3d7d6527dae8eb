"""The campaign file's reader: the agreed format read, and each wrong field refused with one
line that names it."""

from pathlib import Path

import pytest

from overplot.campaign.plan import (
    DEFAULT_DUTCH_ROLL_WN_MIN_RADPS,
    DEFAULT_MINIMUM_DAMPING,
    DEFAULT_ROLL_TAU_MAX_S,
    DEFAULT_SHORT_PERIOD_MAX,
    load_campaign,
)
from overplot.errors import CardError

GOOD = """
[campaign]
name = "demo-envelope"
cards = "cards.toml"
trend_against = "qbar_psf"

[campaign.minimum_damping]
dutch_roll = 0.08
roll_tau_max_s = 1.4
dutch_roll_zeta_wn_radps = 0.15

[[flight]]
name = "flight-01"
file = "flights/f1.parquet"
map = "map.toml"
testpoint = "TP-A"
[[flight.maneuver]]
number = 3
testpoint = "TP-B"

[[flight]]
name = "flight-02"
recording = "recordings/f2"
testpoint = "TP-B"

[[next]]
testpoint = "TP-C"
"""


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    (tmp_path / "cards.toml").write_text("")
    (tmp_path / "map.toml").write_text("")
    (tmp_path / "flights").mkdir()
    (tmp_path / "flights" / "f1.parquet").write_bytes(b"")
    (tmp_path / "recordings" / "f2").mkdir(parents=True)
    return tmp_path


def test_the_agreed_format_is_read_with_paths_from_its_folder(folder: Path) -> None:
    (folder / "campaign.toml").write_text(GOOD)
    plan = load_campaign(folder / "campaign.toml")
    assert plan.name == "demo-envelope" and plan.trend_against == "qbar_psf"
    assert plan.cards == folder.resolve() / "cards.toml" and plan.models is None
    assert plan.minimum_damping == {**DEFAULT_MINIMUM_DAMPING, "dutch_roll": 0.08}
    assert plan.roll_tau_max_s == 1.4 != DEFAULT_ROLL_TAU_MAX_S
    assert plan.dutch_roll_zeta_wn_radps == 0.15
    # not given: MIL-STD-1797A's level 1, class IV, Category A (docs/campaign.md)
    assert (plan.dutch_roll_wn_min_radps, plan.short_period_max) == (1.0, 1.30)
    assert (DEFAULT_DUTCH_ROLL_WN_MIN_RADPS, DEFAULT_SHORT_PERIOD_MAX) == (1.0, 1.30)
    first, second = plan.flights
    assert first.path == folder.resolve() / "flights" / "f1.parquet"
    assert first.channel_map == folder.resolve() / "map.toml"
    assert (first.testpoint_of(1), first.testpoint_of(3)) == ("TP-A", "TP-B")
    assert second.path.is_dir() and second.channel_map is None
    assert plan.next_points == ("TP-C",)


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ('name = "demo-envelope"\n', "", "field campaign.name: expected a string"),
        ('cards = "cards.toml"', 'cards = "nope.toml"', "field campaign.cards: no such path"),
        (
            'cards = "cards.toml"',
            'cards = "cards.toml"\nmodels = "m"',
            "exactly one of 'cards' and 'models'",
        ),
        (
            'trend_against = "qbar_psf"',
            'trend_against = "vt_fps"',
            "field campaign.trend_against: expected one of",
        ),
        (
            "dutch_roll = 0.08",
            "dutch_roll = -1",
            "field campaign.minimum_damping.dutch_roll: expected a positive number",
        ),
        (
            "dutch_roll = 0.08",
            "dutch_rol = 0.08",
            "field campaign.minimum_damping.dutch_rol: unknown",
        ),
        (
            "dutch_roll = 0.08",
            "dutch_roll = 0.08\ndutch_roll_wn_min_radps = 0",
            "field campaign.minimum_damping.dutch_roll_wn_min_radps: expected a positive number",
        ),
        (
            "dutch_roll = 0.08",
            'dutch_roll = 0.08\nshort_period_max = "1.3"',
            "field campaign.minimum_damping.short_period_max: expected a positive number",
        ),
        (
            "dutch_roll = 0.08",
            "dutch_roll = 0.08\nshort_period_max = 0.3",
            "field campaign.minimum_damping.short_period_max: 0.3 is not above the minimum 0.35",
        ),
        (
            'file = "flights/f1.parquet"',
            'file = "flights/f9.parquet"',
            "field flight[0].file: no such file",
        ),
        (
            'file = "flights/f1.parquet"',
            "",
            "flight[0] (flight-01): give exactly one of 'recording' and 'file'",
        ),
        ('testpoint = "TP-A"', "", "field flight[0].testpoint: expected a string"),
        (
            "number = 3",
            "number = 0",
            "field flight[0].maneuver[0].number: expected a maneuver number",
        ),
        (
            'name = "flight-02"',
            'name = "flight-01"',
            "field flight.name: 'flight-01' is given twice",
        ),
        (
            'name = "flight-02"',
            'name = "flight-02"\nmap = "map.toml"',
            "field flight[1].map: a recording has standard channels",
        ),
        (
            '[[next]]\ntestpoint = "TP-C"',
            '[[next]]\ntest_point = "TP-C"',
            "field next[0].test_point: unknown",
        ),
        ("[[next]]", "[[nxt]]", "field nxt: unknown"),
        ("[campaign]", "[campaign", "not valid TOML"),
    ],
)
def test_a_wrong_field_is_one_line_naming_it(
    folder: Path, old: str, new: str, message: str
) -> None:
    assert old in GOOD
    path = folder / "campaign.toml"
    path.write_text(GOOD.replace(old, new, 1))
    with pytest.raises(CardError) as caught:
        load_campaign(path)
    text = str(caught.value)
    assert message in text and str(path) in text and "\n" not in text


def test_the_frequency_floor_and_the_damping_maximum_are_read(folder: Path) -> None:
    text = GOOD.replace(
        "dutch_roll = 0.08",
        "dutch_roll = 0.08\ndutch_roll_wn_min_radps = 0.8\nshort_period_max = 2",
    )
    (folder / "campaign.toml").write_text(text)
    plan = load_campaign(folder / "campaign.toml")
    assert (plan.dutch_roll_wn_min_radps, plan.short_period_max) == (0.8, 2.0)
    assert plan.minimum_damping == {**DEFAULT_MINIMUM_DAMPING, "dutch_roll": 0.08}


def test_a_missing_file_is_one_line(tmp_path: Path) -> None:
    with pytest.raises(CardError, match="no such campaign file"):
        load_campaign(tmp_path / "campaign.toml")
