"""The trend's extrapolation against closed forms: points on a known line give the line back
with no spread; noisy points give scipy's least-squares line (an independent implementation)
and the textbook prediction interval; weights count as repeated points; a next point is
flagged exactly when its lower 2-sigma bound is below the minimum."""

import math
from dataclasses import replace
from typing import Any

import numpy as np
import pytest
from scipy import stats

from overplot.analysis.card_modes import fitted_mode, fitted_modes, predicted_modes, script_probes
from overplot.bank.bank import ModelBank
from overplot.campaign.trend import PREDICTION_SIGMAS, abscissa, fit_line, mode_trend

DEMO_TP1 = "DEMO-TP1-600FPS-H10K"
DEMO_TP2 = "DEMO-TP2-500FPS-H05K"


def test_points_on_a_line_give_the_line_and_no_spread() -> None:
    x = [0.4, 0.5, 0.6, 0.7]
    line = fit_line(x, [0.02 - 0.3 * (v - 0.4) for v in x])
    assert line.slope == pytest.approx(-0.3, abs=1e-12)
    assert line.intercept == pytest.approx(0.02 + 0.3 * 0.4, abs=1e-12)
    value, sigma = line.predict(0.9)
    assert value == pytest.approx(0.02 - 0.3 * 0.5, abs=1e-12) and sigma == pytest.approx(
        0, abs=1e-9
    )


def test_noisy_points_give_scipys_line_and_the_textbook_interval() -> None:
    rng = np.random.default_rng(7)
    x = np.linspace(0.4, 0.85, 8)
    y = 0.01 - 0.2 * x + rng.normal(0.0, 0.01, x.size)
    line = fit_line(x, y)
    ref = stats.linregress(x, y)
    assert line.slope == pytest.approx(ref.slope, rel=1e-10)
    assert line.intercept == pytest.approx(ref.intercept, rel=1e-10)
    # s from scipy's slope standard error: stderr = s / sqrt(Sxx)
    sxx = float(np.sum((x - x.mean()) ** 2))
    s = ref.stderr * math.sqrt(sxx)
    assert line.s == pytest.approx(s, rel=1e-10)
    x0 = 0.95
    value, sigma = line.predict(x0)
    textbook = s * math.sqrt(1.0 + 1.0 / x.size + (x0 - x.mean()) ** 2 / sxx)
    assert value == pytest.approx(ref.intercept + ref.slope * x0, rel=1e-10)
    assert sigma == pytest.approx(textbook, rel=1e-10)


def test_a_weight_counts_as_that_many_repeated_points() -> None:
    x, y, w = [0.4, 0.6, 0.8], [0.0, -0.03, -0.05], [2, 1, 3]
    weighted = fit_line(x, y, w)
    repeated = stats.linregress(np.repeat(x, w), np.repeat(y, w))
    assert weighted.slope == pytest.approx(repeated.slope, rel=1e-12)
    assert weighted.intercept == pytest.approx(repeated.intercept, rel=1e-12)


def test_fewer_than_three_points_are_a_level() -> None:
    level = fit_line([0.4, 0.6], [0.01, 0.03])
    assert level.slope == 0.0 and level.intercept == pytest.approx(0.02)
    assert level.s == pytest.approx(np.std([0.01, 0.03], ddof=1))
    assert math.isnan(fit_line([0.4], [0.01]).s)


def _rows(
    x: float, testpoint: str, flight_zeta: float, linear_zeta: float, k: int
) -> list[dict[str, Any]]:
    head = {
        "flight": f"f{k}",
        "maneuver": 1,
        "testpoint": testpoint,
        "mode": "short_period",
        "mach": x,
        "qbar_psf": 0.0,
        "alt_ft": 0.0,
        "channel": "q_dps",
        "mode_tau_s": None,
    }
    return [
        {**head, "source": s, "mode_wn_radps": 5.0, "mode_zeta": z}
        for s, z in (("flight", flight_zeta), ("linear", linear_zeta))
    ]


def test_a_next_point_is_flagged_when_its_lower_bound_is_below_the_minimum(
    demo_bank: ModelBank,
) -> None:
    """Discrepancies on a known line, noisy: the next point's prediction is the card's
    fitted damping plus the line there, its bound 2 sigma below, flagged by the rule."""
    rng = np.random.default_rng(3)
    xs = [0.40, 0.45, 0.50, 0.55, 0.60]
    rows = []
    for k, x in enumerate(xs):
        d = -0.5 * (x - 0.4) + rng.normal(0.0, 0.005)
        rows += _rows(x, f"TP{k}", 0.5 + d, 0.5, k)
    next_cards = {DEMO_TP1: demo_bank.cards(DEMO_TP1)}
    model = fitted_modes(next_cards[DEMO_TP1])["short_period"]
    x0 = abscissa(next_cards[DEMO_TP1], "mach")
    ds = [r["mode_zeta"] - 0.5 for r in rows if r["source"] == "flight"]
    ref = stats.linregress(xs, ds)
    sxx = float(np.sum((np.array(xs) - np.mean(xs)) ** 2))
    sigma = ref.stderr * math.sqrt(sxx) * math.sqrt(1 + 1 / len(xs) + (x0 - np.mean(xs)) ** 2 / sxx)
    predicted = model.zeta + ref.intercept + ref.slope * x0
    bound = predicted - PREDICTION_SIGMAS * sigma
    for limit, flagged in ((bound + 0.01, True), (bound - 0.01, False)):
        trend = mode_trend(rows, "short_period", against="mach", next_cards=next_cards, limit=limit)
        [nxt] = trend.next_points
        assert nxt.predicted == pytest.approx(predicted, rel=1e-9)
        assert nxt.bound == pytest.approx(bound, rel=1e-9)
        assert nxt.flagged is flagged and nxt.flown == len(xs)
        assert (f"damping bound {bound:.3f} below" in nxt.why) is flagged


def test_the_dutch_roll_is_flagged_on_zeta_times_wn_too(demo_bank: ModelBank) -> None:
    next_cards = {DEMO_TP1: demo_bank.cards(DEMO_TP1)}
    model = fitted_modes(next_cards[DEMO_TP1])["dutch_roll"]
    product = model.zeta * model.wn_radps  # no flight: the model alone
    for minimum, flagged in ((product + 0.01, True), (product - 0.01, False)):
        [nxt] = mode_trend(
            [],
            "dutch_roll",
            against="mach",
            next_cards=next_cards,
            limit=model.zeta - 0.01,
            zeta_wn_min_radps=minimum,
        ).next_points
        assert nxt.flagged is flagged and nxt.flown == 0
        assert ("zeta*wn" in nxt.why) is flagged and "damping bound" not in nxt.why


def test_the_cards_modes_are_their_eigenvalues(demo_bank: ModelBank) -> None:
    """Against the continuous poles of the card's discrete model, computed here apart: the
    short period is a complex pair with wn in range, the roll mode a real pole."""
    for name in (DEMO_TP1, DEMO_TP2):
        cards = demo_bank.cards(name)
        modes = predicted_modes(cards)
        for axis, mode in (("longitudinal", "short_period"), ("lateral", "dutch_roll")):
            model = cards[axis].model
            s = np.log(np.linalg.eigvals(model.A).astype(complex)) / model.dt_s
            wanted = complex(
                -modes[mode].zeta * modes[mode].wn_radps,
                modes[mode].wn_radps * math.sqrt(1 - modes[mode].zeta ** 2),
            )
            assert np.min(np.abs(s - wanted)) < 1e-9
        lateral = cards["lateral"].model
        s = np.log(np.linalg.eigvals(lateral.A).astype(complex)) / lateral.dt_s
        assert np.min(np.abs(s - complex(-1 / modes["roll"].tau_s, 0.0))) < 1e-9


def test_the_next_point_is_the_cards_response_fitted_its_eigenvalues_beside(
    demo_bank: ModelBank,
) -> None:
    """The model at a next point is its card fitted as the flown points are (not its
    eigenvalues, which read more damping for the stick-driven short period); the eigenvalues
    are carried beside it."""
    cards = demo_bank.cards(DEMO_TP1)
    trend = mode_trend([], "short_period", against="mach", next_cards={DEMO_TP1: cards}, limit=0)
    [nxt] = trend.next_points
    eigen = predicted_modes(cards)["short_period"]
    assert nxt.eigen == eigen and nxt.model == fitted_modes(cards)["short_period"]
    assert nxt.model_value == nxt.model.zeta and nxt.model.zeta < eigen.zeta - 0.05
    out = nxt.to_dict()
    assert out["eigen_zeta"] == eigen.zeta and out["model_zeta"] == nxt.model.zeta
    assert nxt.group == "10000 ft"  # DEMO-TP1 is at 10,000 ft: its line


@pytest.mark.parametrize(("wn", "zeta"), [(3.0, 0.25), (6.0, 0.6)])
def test_a_second_order_card_fits_to_its_own_frequency_and_damping(
    demo_bank: ModelBank, wn: float, zeta: float
) -> None:
    """A card whose stick drives q through one closed-form second-order system (no zero):
    the fit of its response to the script's doublet gives that system's wn and zeta back."""
    from overplot.lti.discretize import zoh
    from overplot.lti.statespace import StateSpace

    card = demo_bank.cards(DEMO_TP1)["longitudinal"]
    plant = StateSpace(
        [[0.0, 1.0], [-wn * wn, -2.0 * zeta * wn]], [[0.0], [wn * wn]], [[1.0, 0.0]], [[0.0]],
        states=("x1", "x2"), inputs=("stick_pitch_in",), outputs=("q_dps",),
    )  # fmt: skip
    fitted = fitted_mode(
        replace(card, model=zoh(plant, card.dt_s), tolerances={}, limits={}, deadbands={}),
        "short_period",
        script_probes()["short_period"],
    )
    # within the fit's resolution at 40 Hz (0.2 %), far inside the 0.1-0.2 by which the
    # eigenvalues and the fit of a stick-driven card differ
    assert fitted.wn_radps == pytest.approx(wn, rel=5e-3)
    assert fitted.zeta == pytest.approx(zeta, abs=5e-3)
