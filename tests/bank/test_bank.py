"""The model bank: cards built from test points, checked against scipy's ZOH of the
linearization and against the textbook's published trim."""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
import scipy.signal as sig

from overplot.aircraft.f16 import F16
from overplot.aircraft.linearize import linearize
from overplot.aircraft.trim import trim
from overplot.bank.bank import ModelBank
from overplot.bank.build import SURFACE_DRIVEN, build_bank
from overplot.bank.testpoints import parse_cards
from overplot.bank.tolerances import DEFAULT_TOLERANCES
from overplot.errors import CardError, TrimError
from overplot.paths import PathError

CARDS = """
[[testpoint]]
name = "TP1"
aircraft = "f16"
vt_fps = 502
alt_ft = 0
xcg = 0.35

[[testpoint]]
name = "TP2-wrong-lateral"
aircraft = "f16"
mach = 0.6
alt_ft = 20000
xcg = 0.30
axes = ["lateral"]
[testpoint.model_errors]
L_beta = 0.6
N_r = 1.5
[testpoint.tolerances]
p_dps = {abs = 3.0, rel = 0.2}

[[testpoint]]
name = "TP3-jsbsim"
aircraft = "jsbsim:f16"
vt_fps = 600
alt_ft = 15000
axes = ["longitudinal"]
"""


@pytest.fixture(scope="module")
def bank(tmp_path_factory: pytest.TempPathFactory) -> ModelBank:
    out = tmp_path_factory.mktemp("bank")
    build_bank(parse_cards(CARDS), out, workers=2)
    return ModelBank(out)


def test_index_lists_one_card_per_testpoint_and_axis(bank: ModelBank) -> None:
    assert bank.testpoints == ["TP1", "TP2-wrong-lateral", "TP3-jsbsim"]
    assert bank.axes("TP1") == ["longitudinal", "lateral"]
    assert bank.axes("TP2-wrong-lateral") == ["lateral"]
    for name in bank.testpoints:
        for axis, card in bank.cards(name).items():
            form = SURFACE_DRIVEN[axis]
            assert card.model.inputs == form.inputs and card.model.outputs == form.outputs
            assert card.dt_s == 0.025 and card.drive == "surfaces" and card.model.order == 4


def test_card_is_scipy_zoh_of_the_linearization_subset(bank: ModelBank) -> None:
    aircraft = F16(xcg=0.35)
    from overplot.aircraft.model import FlightCondition

    point = trim(aircraft, FlightCondition(alt_ft=0.0, vt_fps=502.0, xcg=0.35))
    form = SURFACE_DRIVEN["longitudinal"]
    linear = linearize(
        aircraft, point, states=form.states, inputs=form.inputs, outputs=form.outputs
    )
    Ad, Bd, Cd, Dd, _ = sig.cont2discrete((linear.A, linear.B, linear.C, linear.D), 0.025)
    card = bank.card("TP1", "longitudinal")
    np.testing.assert_allclose(card.model.A, Ad, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(card.model.B, Bd, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(card.model.C, Cd, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(card.model.D, Dd, rtol=1e-9, atol=1e-12)


def test_card_carries_the_published_trim(bank: ModelBank) -> None:
    # Stevens, Lewis & Johnson, Table 3.6-3 (xcg 0.35, 502 ft/s, sea level): alpha 0.03691 rad,
    # elevator -0.7588 deg.
    card = bank.card("TP1", "longitudinal")
    assert np.radians(card.trim["alpha_deg"]) == pytest.approx(0.03691, abs=5e-6)
    assert card.trim["elevator_deg"] == pytest.approx(-0.7588, abs=5e-5)
    assert card.limits["elevator_deg"].rate_dps == 60.0  # the aircraft's own limit
    assert card.condition["mach"] == pytest.approx(0.4495, abs=5e-4)


def test_model_errors_scale_exactly_the_named_derivatives(bank: ModelBank) -> None:
    aircraft = F16(xcg=0.30)
    from overplot.aircraft.model import FlightCondition

    point = trim(aircraft, FlightCondition(alt_ft=20000.0, mach=0.6, xcg=0.30))
    form = SURFACE_DRIVEN["lateral"]
    linear = linearize(
        aircraft, point, states=form.states, inputs=form.inputs, outputs=form.outputs
    )
    A = linear.A.copy()
    A[form.states.index("p_radps"), form.states.index("beta_rad")] *= 0.6
    A[form.states.index("r_radps"), form.states.index("r_radps")] *= 1.5
    Ad, _, _, _, _ = sig.cont2discrete((A, linear.B, linear.C, linear.D), 0.025)
    card = bank.card("TP2-wrong-lateral", "lateral")
    np.testing.assert_allclose(card.model.A, Ad, rtol=1e-9, atol=1e-12)
    assert json.loads(card.provenance["model_errors"]) == {"L_beta": 0.6, "N_r": 1.5}
    assert card.tolerances["p_dps"].abs == 3.0  # the card's own, over the default
    assert card.tolerances["beta_deg"] == DEFAULT_TOLERANCES["beta_deg"]  # the default


def test_jsbsim_testpoint_builds_a_stable_longitudinal_card(bank: ModelBank) -> None:
    card = bank.card("TP3-jsbsim", "longitudinal")
    assert card.provenance["aircraft"] == "jsbsim:f16"
    assert card.trim["nz_g"] == pytest.approx(1.0, abs=0.01)


def test_nearest_flight_condition(bank: ModelBank) -> None:
    assert bank.nearest(mach=0.46, alt_ft=1000.0) == "TP1"
    assert bank.nearest(mach=0.58, alt_ft=19000.0) == "TP2-wrong-lateral"
    assert bank.nearest(mach=0.58, alt_ft=19000.0, aircraft="jsbsim:f16") == "TP3-jsbsim"


def test_lookup_errors_name_what_exists(bank: ModelBank) -> None:
    with pytest.raises(KeyError, match="no test point 'TP9'"):
        bank.cards("TP9")
    with pytest.raises(
        KeyError,
        match=r"no longitudinal card for test point 'TP2-wrong-lateral'; it has \['lateral'\]",
    ):
        bank.card("TP2-wrong-lateral", "longitudinal")


def test_untrimmable_testpoint_is_named_and_the_others_are_kept(tmp_path: Path) -> None:
    text = CARDS.split("[[testpoint]]")[1]
    bad = '[[testpoint]]\nname = "TOO-SLOW"\naircraft = "f16"\nvt_fps = 100\nalt_ft = 0\n'
    with pytest.raises(TrimError, match="test point 'TOO-SLOW': .*residual"):
        build_bank(parse_cards("[[testpoint]]" + text + bad), tmp_path)
    assert ModelBank(tmp_path).testpoints == ["TP1"]


def test_a_build_where_nothing_trims_makes_no_bank_folder(tmp_path: Path) -> None:
    bad = '[[testpoint]]\nname = "TOO-SLOW"\naircraft = "f16"\nvt_fps = 100\nalt_ft = 0\n'
    with pytest.raises(TrimError, match="test point 'TOO-SLOW'"):
        build_bank(parse_cards(bad), tmp_path / "bank")
    assert not (tmp_path / "bank").exists()


def test_model_error_on_a_missing_derivative_names_the_field(tmp_path: Path) -> None:
    text = '[[testpoint]]\nname = "X"\naircraft = "f16"\nvt_fps = 502\nalt_ft = 0\n[testpoint.model_errors]\nL_dx = 2\n'
    with pytest.raises(
        CardError, match="testpoint 'X' field 'model_errors.L_dx': unknown derivative"
    ):
        parse_cards(text)
    lateral_only = text.replace("L_dx", "M_alpha").replace(
        "alt_ft = 0\n", 'alt_ft = 0\naxes = ["lateral"]\n'
    )
    with pytest.raises(
        CardError, match="test point 'X': field 'model_errors.M_alpha': the lateral model"
    ):
        build_bank(parse_cards(lateral_only), tmp_path)


def test_missing_bank_says_how_to_make_one(tmp_path: Path) -> None:
    with pytest.raises(CardError, match="no model bank here"):
        ModelBank(tmp_path)


def longitudinal_point(name: str, vt_fps: int) -> str:
    return (
        f'[[testpoint]]\nname = "{name}"\naircraft = "f16"\nvt_fps = {vt_fps}\nalt_ft = 0\n'
        'axes = ["longitudinal"]\n'
    )


def test_a_failed_rebuild_keeps_the_good_test_points_old_and_new(tmp_path: Path) -> None:
    build_bank(parse_cards(longitudinal_point("A", 502) + longitudinal_point("B", 600)), tmp_path)
    with pytest.raises(TrimError, match="test point 'A'"):  # A no longer trims: too slow
        build_bank(
            parse_cards(longitudinal_point("A", 100) + longitudinal_point("C", 550)), tmp_path
        )
    bank = ModelBank(tmp_path)
    assert bank.testpoints == ["A", "B", "C"]
    assert bank.card("A", "longitudinal").condition["vt_fps"] == pytest.approx(502)  # the old A
    assert bank.card("C", "longitudinal").condition["vt_fps"] == pytest.approx(550)


def test_a_testpoint_name_never_writes_outside_the_bank(tmp_path: Path) -> None:
    (good,) = parse_cards(longitudinal_point("A", 502))
    escaping = dataclasses.replace(good, name="../../escaped")  # past the card parser's check
    with pytest.raises(PathError, match="not a file name"):
        build_bank([escaping], tmp_path / "bank")
    assert list(tmp_path.rglob("*.json")) == []
