"""The campaign's trend plots: per mode, frequency and damping (the roll mode: its time
constant) against the abscissa; the flight's test points with their error bars (the standard
error of the mean of the maneuvers there), each model's, the linear model at the planned next
points and the flight predicted there with its 2-sigma bound, the requirements as lines (the
damping's minimum and maximum, the roll time constant's maximum, the Dutch roll's frequency
floor on the frequency panel), a flagged next point in red with its numbers. Into one PDF
and the same figures as PNGs.

Each model is drawn as one line per secondary condition (``Point.group``: the altitude when
the abscissa is Mach), so two altitudes give two lines, not one zigzag between them; a
group's line is told by its marker and labelled with it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only: no display is needed or wanted

from matplotlib.axes import Axes
from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure

from overplot.campaign.trend import ModeTrend
from overplot.palette import TRACE_COLOURS
from overplot.paths import write_file

PDF_NAME = "campaign.pdf"
PNG_FOLDER = "png"
FLAGGED = "#d00000"
LABEL_STEP = 0.14  # of the axes' height: a flagged label (up to three lines of 7 pt) and a gap
TITLES = {"short_period": "Short period", "dutch_roll": "Dutch roll", "roll": "Roll subsidence"}
LABELS = {"mach": "Mach", "qbar_psf": "dynamic pressure, psf", "alt_ft": "altitude, ft"}


def _sources(trend: ModeTrend) -> list[str]:
    return list(dict.fromkeys(s for p in trend.points for s in p.wn if s != "discrepancy"))


GROUP_MARKERS = ("o", "^", "v", "D", "P", "X")


def groups(trend: ModeTrend) -> list[str]:
    """The lines of a trend's plot, in the order of their first point."""
    return list(dict.fromkeys(p.group for p in sorted(trend.points, key=lambda p: p.x)))


def _panel(ax: Axes, trend: ModeTrend, *, frequency: bool) -> None:
    key = "wn" if frequency else "value"
    lines = groups(trend)
    for source in _sources(trend):
        colour = TRACE_COLOURS.get(source, TRACE_COLOURS["other"])
        for k, group in enumerate(lines):
            have = sorted(
                (p for p in trend.points if p.group == group and source in getattr(p, key)),
                key=lambda p: p.x,
            )
            xs = [p.x for p in have]
            means = [getattr(p, key)[source][0] for p in have]
            errors = [getattr(p, key)[source][1] for p in have]
            marker = GROUP_MARKERS[k % len(GROUP_MARKERS)]
            at = f", {group}" if group and len(lines) > 1 else ""
            if source == "flight":
                ax.errorbar(
                    xs,
                    means,
                    yerr=[0.0 if math.isnan(e) else e for e in errors],
                    fmt=marker,
                    color=colour,
                    capsize=3,
                    label=f"flight{at}",
                )
            else:
                ax.plot(
                    xs,
                    means,
                    "-" if source == "linear" else "--",
                    marker=marker,
                    ms=4,
                    color=colour,
                    label=f"{source} model{at}",
                )
    nexts = trend.next_points
    if nexts:
        model = [n.model.wn_radps if frequency else n.model_value for n in nexts]
        ax.plot(
            [n.x for n in nexts],
            model,
            "s",
            mfc="none",
            color=TRACE_COLOURS["linear"],
            label="linear model, next points",
        )
    floors = [n for n in nexts if n.wn_min_radps is not None]
    floor = floors[0].wn_min_radps if floors else None
    if frequency and floor is not None:  # the flight's frequency predicted there, against the floor
        for n in floors:
            spread = n.wn_predicted_radps - n.wn_bound_radps
            ax.errorbar([n.x], [n.wn_predicted_radps], yerr=[[spread], [spread]], fmt="D",
                        mfc="none", color=FLAGGED if n.flagged else TRACE_COLOURS["flight"],
                        capsize=4)  # fmt: skip
        ax.axhline(floor, color=FLAGGED, lw=0.8, ls=":", label=f"requirement {floor:g} rad/s")
    if not frequency:
        stacked = 0  # flagged labels, from the top right down: next points often share a Mach
        for n in nexts:
            colour = FLAGGED if n.flagged else TRACE_COLOURS["flight"]
            spread = abs(n.predicted - n.bound)
            ax.errorbar(
                [n.x],
                [n.predicted],
                yerr=[[spread], [spread]],
                fmt="D",
                mfc="none",
                color=colour,
                capsize=4,
            )
            if n.flagged:
                ax.annotate(
                    f"{n.testpoint}: predicted {n.predicted:.3f}\n{n.why.replace('; ', chr(10))}",
                    (n.x, n.bound),
                    xytext=(0.98, 0.97 - LABEL_STEP * stacked),
                    textcoords="axes fraction",
                    ha="right",
                    va="top",
                    arrowprops={"arrowstyle": "-", "color": FLAGGED, "lw": 0.6},
                    color=FLAGGED,
                    fontsize=7,
                )
                stacked += 1
        limit = nexts[0].limit if nexts else None
        if limit is not None:
            ax.axhline(limit, color=FLAGGED, lw=0.8, ls=":", label=f"requirement {limit:g}")
        maximum = nexts[0].maximum if nexts else None
        if maximum is not None:
            ax.axhline(maximum, color=FLAGGED, lw=0.8, ls="-.", label=f"maximum {maximum:g}")
    ax.set_ylabel(
        "natural frequency, rad/s"
        if frequency
        else ("time constant, s" if trend.quantity == "tau_s" else "damping ratio")
    )
    ax.grid(True, lw=0.3)


def trend_figure(trend: ModeTrend, campaign: str) -> Figure:
    """One mode's page: frequency above, damping (or time constant) below."""
    figure = Figure(figsize=(8.27, 11.69 / 1.6))
    top, bottom = figure.subplots(2, 1, sharex=True)
    _panel(top, trend, frequency=True)
    _panel(bottom, trend, frequency=False)
    bottom.set_xlabel(LABELS.get(trend.against, trend.against))
    flagged = [n.testpoint for n in trend.next_points if n.flagged]
    figure.suptitle(
        f"{campaign}: {TITLES[trend.mode]}"
        + (f" - FLAGGED: {', '.join(flagged)}" if flagged else ""),
        color=FLAGGED if flagged else "black",
    )
    if not trend.points:
        top.text(0.5, 0.5, "no maneuver excited this mode", transform=top.transAxes, ha="center")
    top.legend(fontsize=7, loc="best")
    bottom.legend(fontsize=7, loc="best")
    figure.tight_layout()
    return figure


def listing_figure(campaign: str, flights: Sequence[str]) -> Figure:
    """The PDF's first page: one line a flight (its test point, how it ran, its markers)."""
    figure = Figure(figsize=(8.27, 11.69))
    figure.suptitle(f"{campaign}: {len(flights)} flights")
    per_line = min(0.03, 0.9 / max(1, len(flights)))
    for k, line in enumerate(flights):
        figure.text(0.05, 0.93 - k * per_line, line, fontsize=min(8.0, 600 * per_line / 2.2),
                    family="monospace", va="top", wrap=True)  # fmt: skip
    return figure


def write_plots(
    trends: Sequence[ModeTrend], campaign: str, out: Path, *, flights: Sequence[str] = ()
) -> tuple[Path, list[Path]]:
    """The campaign PDF (the flights' listing, then a page a mode) and one PNG a mode, in
    ``out``."""
    figures = [trend_figure(t, campaign) for t in trends]

    def pdf(partial: Path) -> None:
        with PdfPages(partial) as pages:
            if flights:
                pages.savefig(listing_figure(campaign, flights))
            for figure in figures:
                pages.savefig(figure)

    def png(figure: Figure) -> Callable[[Path], None]:
        return lambda partial: figure.savefig(partial, format="png", dpi=110)

    pngs = [
        write_file(out / PNG_FOLDER / f"{t.mode}.png", png(f), replace=True)
        for t, f in zip(trends, figures, strict=True)
    ]
    return write_file(out / PDF_NAME, pdf, replace=True), pngs
