"""The trend plots draw one line per altitude: points at two altitudes, interleaved in Mach,
give two model lines, each through its own altitude's points in order, never one line
zigzagging between them."""

import numpy as np

from overplot.campaign.plots import groups, trend_figure
from overplot.campaign.trend import ModeTrend, Point, secondary_label


def _point(name: str, mach: float, alt_ft: float, zeta: float) -> Point:
    values = {"flight": (zeta + 0.01, 0.002), "linear": (zeta, float("nan"))}
    return Point(name, mach, 2, dict(values), dict(values), secondary_label("mach", alt_ft))


def test_two_altitudes_give_two_lines_each_in_order() -> None:
    # high altitude 0.1 less damped: one line through all six would zigzag
    low = [_point(f"L{k}", m, 10000.0, 0.5 - 0.2 * m) for k, m in enumerate((0.4, 0.6, 0.8))]
    high = [_point(f"H{k}", m, 20000.0, 0.4 - 0.2 * m) for k, m in enumerate((0.5, 0.7, 0.9))]
    trend = ModeTrend("short_period", "zeta", "mach", [*low, *high], None, [])
    assert groups(trend) == ["10000 ft", "20000 ft"]
    figure = trend_figure(trend, "test")
    bottom = figure.axes[1]
    model_lines = [line for line in bottom.get_lines() if line.get_label().startswith("linear")]
    assert [line.get_label() for line in model_lines] == [
        "linear model, 10000 ft",
        "linear model, 20000 ft",
    ]
    for line, points in zip(model_lines, (low, high), strict=True):
        np.testing.assert_array_equal(line.get_xdata(), [p.x for p in points])
        np.testing.assert_array_equal(line.get_ydata(), [p.value["linear"][0] for p in points])


def test_the_secondary_condition_is_rounded_to_its_step() -> None:
    assert secondary_label("mach", 9987.0) == "10000 ft"
    assert secondary_label("alt_ft", 0.612) == "Mach 0.60"
    assert secondary_label("mach", float("nan")) == ""


def test_the_frequency_floor_and_the_damping_maximum_are_drawn() -> None:
    """The Dutch roll's floor on the frequency panel, the short period's maximum on the
    damping panel, each at its value; a flagged next point's prediction drawn in red."""
    from overplot.analysis.card_modes import CardMode
    from overplot.campaign.plots import FLAGGED
    from overplot.campaign.trend import NextPoint

    nxt = NextPoint("N", 0.9, CardMode(1.1, 0.4), 0.4, 0.0, 0.05, 0.4, 0.3, 0.19, True, 3,
                    "frequency lower bound 0.9 rad/s below 1 rad/s", None, "", 0.5, 1.3, 1.1,
                    0.9, 1.0)  # fmt: skip
    figure = trend_figure(ModeTrend("dutch_roll", "zeta", "mach", [], None, [nxt]), "test")
    top, bottom = figure.axes[:2]
    floors = [line for line in top.get_lines() if line.get_label() == "requirement 1 rad/s"]
    assert [list(line.get_ydata()) for line in floors] == [[1.0, 1.0]]
    maxima = [line for line in bottom.get_lines() if line.get_label() == "maximum 1.3"]
    assert [list(line.get_ydata()) for line in maxima] == [[1.3, 1.3]]
    assert any(line.get_color() == FLAGGED and list(line.get_ydata()) == [1.1]
               for line in top.get_lines())  # fmt: skip
