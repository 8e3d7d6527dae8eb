"""The limits judged on the other side: the short period's damping maximum (its upper 2-sigma
bound above it) and the Dutch roll's frequency floor (the frequency's lower 2-sigma bound below
it). Discrepancies on a known line, noisy; the expected bound from scipy's least-squares line
and the textbook prediction interval (independent of the trend's code), the limit set just
either side of it."""

import math
from typing import Any

import numpy as np
import pytest
from scipy import stats

from overplot.analysis.card_modes import fitted_modes
from overplot.bank.bank import ModelBank
from overplot.campaign.trend import PREDICTION_SIGMAS, abscissa, mode_trend

DEMO_TP1 = "DEMO-TP1-600FPS-H10K"
XS = [0.40, 0.45, 0.50, 0.55, 0.60]


def _scipy_prediction(xs: list[float], ds: list[float], x0: float) -> tuple[float, float]:
    """The line's value at ``x0`` and the sigma of one new point there, from scipy."""
    ref = stats.linregress(xs, ds)
    sxx = float(np.sum((np.array(xs) - np.mean(xs)) ** 2))
    s = ref.stderr * math.sqrt(sxx)
    sigma = s * math.sqrt(1 + 1 / len(xs) + (x0 - np.mean(xs)) ** 2 / sxx)
    return ref.intercept + ref.slope * x0, sigma


def _rows(mode: str, flight: tuple[float, float], linear: tuple[float, float], x: float,
          k: int) -> list[dict[str, Any]]:  # fmt: skip
    """One maneuver at Mach ``x``: the flight's and the linear model's (wn, zeta)."""
    head = {"flight": f"f{k}", "maneuver": 1, "testpoint": f"TP{k}", "mode": mode, "mach": x,
            "qbar_psf": 0.0, "alt_ft": 10000.0, "mode_tau_s": None}  # fmt: skip
    return [
        {**head, "source": s, "mode_wn_radps": wn, "mode_zeta": z}
        for s, (wn, z) in (("flight", flight), ("linear", linear))
    ]


def test_the_short_period_is_flagged_when_its_upper_bound_is_above_the_maximum(
    demo_bank: ModelBank,
) -> None:
    rng = np.random.default_rng(11)
    ds = [0.8 * (x - 0.4) + rng.normal(0.0, 0.01) for x in XS]  # damping growing with Mach
    rows = [r for k, (x, d) in enumerate(zip(XS, ds, strict=True)) for r in
            _rows("short_period", (5.0, 0.6 + d), (5.0, 0.6), x, k)]  # fmt: skip
    cards = {DEMO_TP1: demo_bank.cards(DEMO_TP1)}
    model = fitted_modes(cards[DEMO_TP1])["short_period"]
    d0, sigma = _scipy_prediction(XS, ds, abscissa(cards[DEMO_TP1], "mach"))
    upper = model.zeta + d0 + PREDICTION_SIGMAS * sigma
    for maximum, flagged in ((upper - 0.005, True), (upper + 0.005, False)):
        [nxt] = mode_trend(rows, "short_period", against="mach", next_cards=cards,
                           limit=0.05, maximum=maximum).next_points  # fmt: skip
        assert nxt.upper_bound == pytest.approx(upper, rel=1e-9)
        assert nxt.flagged is flagged and nxt.maximum == maximum
        assert (f"damping upper bound {upper:.3f} above {maximum:g}" in nxt.why) is flagged
        assert "damping bound" not in nxt.why  # the minimum is clear
        assert nxt.to_dict()["upper_bound"] == pytest.approx(upper, rel=1e-9)


def test_the_dutch_roll_is_flagged_when_its_frequency_lower_bound_is_below_the_floor(
    demo_bank: ModelBank,
) -> None:
    rng = np.random.default_rng(5)
    ds = [-2.0 * (x - 0.4) + rng.normal(0.0, 0.02) for x in XS]  # frequency falling with Mach
    rows = [r for k, (x, d) in enumerate(zip(XS, ds, strict=True)) for r in
            _rows("dutch_roll", (3.0 + d, 0.3), (3.0, 0.3), x, k)]  # fmt: skip
    cards = {DEMO_TP1: demo_bank.cards(DEMO_TP1)}
    model = fitted_modes(cards[DEMO_TP1])["dutch_roll"]
    d0, sigma = _scipy_prediction(XS, ds, abscissa(cards[DEMO_TP1], "mach"))
    predicted = model.wn_radps + d0
    lower = predicted - PREDICTION_SIGMAS * sigma
    for floor, flagged in ((lower + 0.005, True), (lower - 0.005, False)):
        [nxt] = mode_trend(rows, "dutch_roll", against="mach", next_cards=cards,
                           limit=0.01, wn_min_radps=floor).next_points  # fmt: skip
        assert nxt.wn_predicted_radps == pytest.approx(predicted, rel=1e-9)
        assert nxt.wn_bound_radps == pytest.approx(lower, rel=1e-9)
        assert nxt.flagged is flagged and nxt.wn_min_radps == floor
        wanted = f"frequency lower bound {lower:.3f} rad/s below {floor:g} rad/s"
        assert (wanted in nxt.why) is flagged and "damping bound" not in nxt.why
        assert nxt.to_dict()["wn_bound_radps"] == pytest.approx(lower, rel=1e-9)
