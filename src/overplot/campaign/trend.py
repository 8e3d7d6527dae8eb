"""The campaign's trend: per mode, frequency and damping against the flight condition for the
flight and each model, the linear model's prediction at the planned next points, the
flight-minus-model discrepancy extrapolated to them, and the next points flagged where the
extrapolated damping may fall below the minimum (docs/campaign.md, "The trend").

The discrepancy (flight minus the linear model, the same fit of each: whatever the fit's own
bias, it cancels) is taken per test point (the mean of its maneuvers, weighted by their
number) and a weighted least-squares line is drawn through it against the abscissa; at a next
point ``x0`` it predicts ``d(x0)`` with the 2-sigma prediction interval of one new maneuver,

    sigma_pred^2 = s^2 (1 + x0' (X' W X)^-1 x0),   s^2 = sum w_i r_i^2 / (n - 2),

the textbook formula (with unit weights: ``s^2 (1 + 1/n + (x0 - xbar)^2 / Sxx)``). With fewer
than three test points there is no line: the weighted mean discrepancy is carried flat, its
interval from the test points' spread about it (none from one test point). The flight's
predicted damping at a next point is the linear model's plus ``d(x0)``; it is flagged when its
lower 2-sigma bound is below the minimum (for the roll mode: the upper bound of its time
constant above the maximum), when its upper bound is above a maximum (the short period's), or
when the frequency's lower bound (the model's frequency plus the frequency discrepancy's line,
drawn alike) is below a floor (the Dutch roll's): each limit on its unsafe side.

Like for like: the linear model at a next point is its card's simulated response to the
script's input, fitted by the same second-order fit as the flight and the models at the flown
points (``card_modes.fitted_mode``, with the zero-order hold of the linear source there);
the card's eigenvalues are kept beside it (``eigen``),
not used, since they read up to 0.2 more damping at Mach 0.9 than that fit of the same model.

Points are also told apart by the condition the abscissa does not show (``SECONDARY``: the
altitude against Mach or dynamic pressure, the Mach against altitude), so that a plot draws
one line per altitude, not one zigzag through both.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from overplot.aircraft.atmosphere import adc_mach_qbar
from overplot.analysis.card_modes import CardMode, fitted_modes, predicted_modes
from overplot.campaign.plan import MODES, Campaign
from overplot.lti.card import ModelCard

QUANTITIES = {"short_period": "zeta", "dutch_roll": "zeta", "roll": "tau_s"}
"""What each mode's requirement is judged on: the damping ratio, or the roll time constant."""
PREDICTION_SIGMAS = 2.0
SECONDARY = {"mach": ("alt_ft", 1000.0), "qbar_psf": ("alt_ft", 1000.0), "alt_ft": ("mach", 0.05)}
"""Per abscissa, the condition that separates the points' lines and the step it is told in."""


def secondary_label(against: str, value: float) -> str:
    """The line a point belongs to: its secondary condition rounded to ``SECONDARY``'s step
    (``"10000 ft"``, ``"Mach 0.60"``; ``""`` when unknown)."""
    name, step = SECONDARY[against]
    if not math.isfinite(value):
        return ""
    rounded = round(value / step) * step
    return f"{rounded:.0f} ft" if name == "alt_ft" else f"Mach {rounded:.2f}"


@dataclass(frozen=True)
class Line:
    """A weighted least-squares line (or, with fewer than three points, a level: ``slope``
    0) and what its prediction interval needs."""

    intercept: float
    slope: float
    s: float  # the residual standard deviation of a unit-weight point (NaN: unknown)
    n: int
    xtwx_inv: np.ndarray  # (X' W X)^-1 of the line (1x1 for a level)

    def predict(self, x0: float) -> tuple[float, float]:
        """The value at ``x0`` and the standard deviation of one new unit-weight point."""
        row = np.array([1.0, x0]) if self.xtwx_inv.shape == (2, 2) else np.array([1.0])
        value = self.intercept + self.slope * x0
        return value, self.s * math.sqrt(1.0 + float(row @ self.xtwx_inv @ row))


def fit_line(x: Sequence[float], y: Sequence[float], w: Sequence[float] | None = None) -> Line:
    """The weighted least-squares line through ``(x, y)`` with weights ``w`` (default 1);
    a weighted level through fewer than three points (or points at one abscissa), its
    ``s`` the points' spread about it (NaN for one point)."""
    xs, ys = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    ws = np.ones_like(xs) if w is None else np.asarray(w, dtype=np.float64)
    n = xs.size
    if n == 0:
        raise ValueError("no points to draw a line through")
    line = n >= 3 and float(np.ptp(xs)) > 0.0
    design = np.column_stack([np.ones(n), xs]) if line else np.ones((n, 1))
    xtwx_inv = np.linalg.inv(design.T @ (design * ws[:, None]))
    beta = xtwx_inv @ design.T @ (ws * ys)
    residuals = ys - design @ beta
    dof = n - design.shape[1]
    s = math.sqrt(float(np.sum(ws * residuals**2)) / dof) if dof > 0 else math.nan
    return Line(float(beta[0]), float(beta[1]) if line else 0.0, s, n, xtwx_inv)


@dataclass(frozen=True)
class Point:
    """One test point flown: its abscissa, per source the mean (and the standard error of the
    mean, NaN with one maneuver) of the mode's frequency and of its judged quantity."""

    testpoint: str
    x: float
    n: int
    wn: dict[str, tuple[float, float]]
    value: dict[str, tuple[float, float]]
    group: str = ""  # its line (``secondary_label``)
    # ``wn`` and ``value`` also hold ``"discrepancy"``: flight minus linear, maneuver by maneuver


@dataclass(frozen=True)
class NextPoint:
    """A planned next point: the linear model there (fitted as the flown points are; its
    card's eigenvalues in ``eigen``), the extrapolated discrepancy and the flight's predicted
    value with its 2-sigma bound, and whether it is flagged."""

    testpoint: str
    x: float
    model: CardMode
    model_value: float
    discrepancy: float
    sigma: float
    predicted: float
    bound: float
    limit: float
    flagged: bool
    flown: int  # the test points the discrepancy was drawn from (0: the model alone)
    why: str = ""  # what the flag is for, with the numbers ("" when clear)
    eigen: CardMode | None = None  # the card's eigenvalues there
    group: str = ""  # its line (``secondary_label``)
    upper_bound: float = math.nan  # the judged quantity's upper 2-sigma bound
    maximum: float | None = None  # the damping's maximum it is judged against (short period)
    wn_predicted_radps: float = math.nan  # the model's frequency plus its discrepancy there
    wn_bound_radps: float = math.nan  # its lower 2-sigma bound
    wn_min_radps: float | None = None  # the frequency floor it is judged against (Dutch roll)

    def to_dict(self) -> dict[str, Any]:
        out = {k: v for k, v in vars(self).items() if k not in ("model", "eigen")}
        out["model_wn_radps"], out["model_zeta"] = self.model.wn_radps, self.model.zeta
        out["model_tau_s"] = self.model.tau_s
        eigen = self.eigen
        out["eigen_wn_radps"] = eigen.wn_radps if eigen else None
        out["eigen_zeta"] = eigen.zeta if eigen else None
        out["eigen_tau_s"] = eigen.tau_s if eigen else None
        return {
            k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in out.items()
        }


@dataclass(frozen=True)
class ModeTrend:
    mode: str
    quantity: str
    against: str
    points: list[Point]
    line: Line | None
    next_points: list[NextPoint]
    wn_line: Line | None = None  # the frequency discrepancy's line


def _mean_and_error(values: Sequence[float]) -> tuple[float, float]:
    a = np.asarray(values, dtype=np.float64)
    error = float(np.std(a, ddof=1) / math.sqrt(a.size)) if a.size > 1 else math.nan
    return float(np.mean(a)), error


def _points(rows: Sequence[Mapping[str, Any]], mode: str, against: str) -> list[Point]:
    """The test points flown in ``mode``: per maneuver the fitted sources, grouped."""
    quantity = "mode_tau_s" if QUANTITIES[mode] == "tau_s" else "mode_zeta"
    by_maneuver: dict[tuple[str, int], dict[str, Mapping[str, Any]]] = {}
    for row in rows:
        fitted = row.get("mode_wn_radps") is not None and row.get(quantity) is not None
        if row.get("mode") == mode and fitted:
            by_maneuver.setdefault((row["flight"], row["maneuver"]), {})[row["source"]] = row
    by_point: dict[str, list[dict[str, Mapping[str, Any]]]] = {}
    for sources in by_maneuver.values():
        if "flight" in sources and "linear" in sources:
            by_point.setdefault(sources["flight"]["testpoint"], []).append(sources)
    points = []
    for testpoint, maneuvers in by_point.items():
        names = dict.fromkeys(s for m in maneuvers for s in m)
        wn, value = {}, {}
        for source in names:
            have = [m[source] for m in maneuvers if source in m]
            wn[source] = _mean_and_error([r["mode_wn_radps"] for r in have])
            value[source] = _mean_and_error([r[quantity] for r in have])
        # the discrepancy, maneuver by maneuver (each flight against its own prediction)
        d = [m["flight"][quantity] - m["linear"][quantity] for m in maneuvers]
        value["discrepancy"] = _mean_and_error(d)
        d_wn = [m["flight"]["mode_wn_radps"] - m["linear"]["mode_wn_radps"] for m in maneuvers]
        wn["discrepancy"] = _mean_and_error(d_wn)
        x = float(np.mean([m["flight"][against] for m in maneuvers]))
        other = SECONDARY[against][0]
        side = float(np.mean([m["flight"].get(other, math.nan) for m in maneuvers]))
        group = secondary_label(against, side)
        points.append(Point(testpoint, x, len(maneuvers), wn, value, group))
    return sorted(points, key=lambda p: p.x)


def abscissa(cards: Mapping[str, ModelCard], against: str) -> float:
    """A test point's abscissa from its cards' condition (as the flight's channels give it)."""
    condition = next(iter(cards.values())).condition
    if against == "alt_ft":
        return condition["alt_ft"]
    mach, qbar = adc_mach_qbar(condition["vt_fps"], condition["alt_ft"])
    return condition.get("mach", mach) if against == "mach" else qbar


def _group(cards: Mapping[str, ModelCard], against: str) -> str:
    return secondary_label(against, abscissa(cards, SECONDARY[against][0]))


def _extrapolated(line: Line | None, x0: float) -> tuple[float, float, float]:
    """A discrepancy's line at ``x0``: its value, its sigma and the 2-sigma margin (none
    without a spread: no line, or one test point)."""
    d, sigma = line.predict(x0) if line else (0.0, math.nan)
    return d, sigma, PREDICTION_SIGMAS * sigma if math.isfinite(sigma) else 0.0


def _line(points: Sequence[Point], key: str) -> Line | None:
    if not points:
        return None
    ys = [getattr(p, key)["discrepancy"][0] for p in points]
    return fit_line([p.x for p in points], ys, [p.n for p in points])


def mode_trend(
    rows: Sequence[Mapping[str, Any]],
    mode: str,
    *,
    against: str,
    next_cards: Mapping[str, Mapping[str, ModelCard]],
    limit: float,
    zeta_wn_min_radps: float | None = None,
    maximum: float | None = None,
    wn_min_radps: float | None = None,
) -> ModeTrend:
    """The trend of ``mode`` over the campaign's rows, and its next points (their cards by
    test point), judged against ``limit`` (a minimum damping, or a maximum time constant)
    and, given, a minimum of the damping bound times the model's frequency (Dutch roll), a
    maximum damping (the short period: its upper bound) and a frequency floor (the Dutch
    roll: the frequency's lower bound)."""
    points = _points(rows, mode, against)
    quantity = QUANTITIES[mode]
    line, wn_line = _line(points, "value"), _line(points, "wn")
    nexts = []
    for name, cards in next_cards.items():
        model = fitted_modes(cards).get(mode)
        if model is None:
            continue
        eigen = predicted_modes(cards).get(mode)
        x0 = abscissa(cards, against)
        model_value = model.tau_s if quantity == "tau_s" and model.tau_s else model.zeta
        d, sigma, margin = _extrapolated(line, x0)
        predicted = model_value + d
        upper = predicted + margin
        d_wn, _, margin_wn = _extrapolated(wn_line, x0)
        wn_predicted = model.wn_radps + d_wn
        why = []
        if quantity == "tau_s":
            bound = upper
            if bound > limit:
                why.append(f"time constant bound {bound:.3f} s above {limit:g} s")
        else:
            bound = predicted - margin
            if bound < limit:
                why.append(f"damping bound {bound:.3f} below {limit:g}")
            product = bound * model.wn_radps
            if zeta_wn_min_radps is not None and product < zeta_wn_min_radps:
                why.append(f"zeta*wn {product:.3f} rad/s below {zeta_wn_min_radps:g}")
            if maximum is not None and upper > maximum:
                why.append(f"damping upper bound {upper:.3f} above {maximum:g}")
        if wn_min_radps is not None and wn_predicted - margin_wn < wn_min_radps:
            why.append(
                f"frequency lower bound {wn_predicted - margin_wn:.3f} rad/s "
                f"below {wn_min_radps:g} rad/s"
            )
        nexts.append(
            NextPoint(
                name,
                x0,
                model,
                model_value,
                d,
                sigma,
                predicted,
                bound,
                limit,
                bool(why),
                line.n if line else 0,
                "; ".join(why),
                eigen,
                _group(cards, against),
                upper,
                maximum,
                wn_predicted,
                wn_predicted - margin_wn,
                wn_min_radps,
            )
        )
    return ModeTrend(mode, quantity, against, points, line, nexts, wn_line)


def campaign_trends(
    campaign: Campaign,
    rows: Sequence[Mapping[str, Any]],
    next_cards: Mapping[str, Mapping[str, ModelCard]],
    against: str,
) -> list[ModeTrend]:
    """Every mode's trend (``plan.MODES``), judged against the campaign's limits."""
    limits = {**campaign.minimum_damping, "roll": campaign.roll_tau_max_s}
    return [
        mode_trend(
            rows,
            mode,
            against=against,
            next_cards=next_cards,
            limit=limits[mode],
            zeta_wn_min_radps=campaign.dutch_roll_zeta_wn_radps if mode == "dutch_roll" else None,
            maximum=campaign.short_period_max if mode == "short_period" else None,
            wn_min_radps=campaign.dutch_roll_wn_min_radps if mode == "dutch_roll" else None,
        )
        for mode in MODES
    ]
