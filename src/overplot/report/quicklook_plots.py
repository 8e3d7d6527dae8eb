"""The quick-look page's pictures and tables, each drawn on the axes it is given from a
``QuickLook`` (``report.quick_look``): the modes on the s-plane, the identified derivatives
against the card's values, the modes' table and the channels' verdicts."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from matplotlib.axes import Axes
from matplotlib.transforms import Bbox

from overplot.compare.metrics import DISAGREES, NOT_EXCITED
from overplot.report.quick_look import QuickLook
from overplot.report.style import COLOURS
from overplot.report.summary_page import FAILED_FILL, QUIET_COLOUR

MARKERS = {"flight": "o", "linear": "s", "nonlinear": "D"}
FONT_PT = 8


def _colour(source: str) -> str:
    return COLOURS.get(source, COLOURS["other"])


def s_plane(ax: Axes, look: QuickLook) -> None:
    """Each source's upper pole with its 1-sigma bars (and the roll mode's real pole where
    the fit had one), lines of constant damping ratio behind."""
    ax.set_title("Modes on the s-plane (pole, 1-sigma bars)", fontsize=9, loc="left")
    ax.set_xlabel("real part, rad/s", fontsize=FONT_PT)
    ax.set_ylabel("imaginary part, rad/s", fontsize=FONT_PT)
    ax.tick_params(labelsize=FONT_PT)
    ax.grid(True, color="#e2e2e2")
    ax.axvline(0.0, color="#888888", linewidth=0.8)
    if not look.modes:
        ax.text(0.5, 0.5, f"no estimate: {look.modes_note}", ha="center", va="center",
                fontsize=FONT_PT, transform=ax.transAxes, wrap=True)  # fmt: skip
        return
    reach = 1.3 * max(max(m.wn_radps for m in look.modes),
                      max((m.roll_pole_radps or 0.0) for m in look.modes))  # fmt: skip
    for zeta in (0.1, 0.3, 0.5, 0.7):
        root = (1.0 - zeta**2) ** 0.5
        ax.plot([0.0, -zeta * reach], [0.0, root * reach], color="#cccccc", linewidth=0.6)
        ax.annotate(f"ζ {zeta}", (-zeta * reach, root * reach), fontsize=6, color="#888888")
    for m in look.modes:
        colour = _colour(m.source)
        ax.errorbar(m.re_radps, m.im_radps, xerr=m.re_sigma_radps, yerr=m.im_sigma_radps,
                    fmt=MARKERS.get(m.source, "^"), color=colour, mfc="none", capsize=3,
                    label=f"{m.source}: ωn {m.wn_radps:.2f}, ζ {m.zeta:.2f}")  # fmt: skip
        if m.roll_pole_radps is not None:
            ax.plot(-m.roll_pole_radps, 0.0, "x", color=colour, markersize=7)
    ax.set_xlim(-reach, 0.15 * reach)
    ax.set_ylim(-0.05 * reach, reach)
    ax.legend(fontsize=7, loc="lower left")


def derivative_bars(ax: Axes, look: QuickLook) -> None:
    """Each identified derivative as a bar of its estimate over the card's value (1 is the
    card's), with its 2-sigma bound; "not identified" when no identification was run."""
    ax.set_title("Identified derivatives, estimate / card value (2-sigma bars)", fontsize=9,
                 loc="left")  # fmt: skip
    if not look.identified:
        ax.axis("off")
        ax.text(0.5, 0.5, f"not identified\n({look.identification_note})", ha="center",
                va="center", fontsize=9, transform=ax.transAxes, wrap=True)  # fmt: skip
        return
    rows = [d for d in look.derivatives if d.card != 0.0]
    names = [d.name for d in rows]
    ratio = [d.estimate / d.card for d in rows]
    bound = [d.bound_2sigma / abs(d.card) for d in rows]
    colours = [FAILED_FILL if d.moved else "#9ecae1" for d in rows]
    positions = list(range(len(rows)))
    ax.barh(positions, ratio, xerr=bound, color=colours, edgecolor="#333333", capsize=3)
    ax.axvline(1.0, color="#000000", linewidth=1.0, linestyle="--", label="card's value")
    ax.axvline(0.0, color="#888888", linewidth=0.6)
    ax.set_yticks(positions, names, fontsize=FONT_PT)
    ax.invert_yaxis()
    ax.tick_params(labelsize=FONT_PT)
    ax.legend(fontsize=7, loc="lower right")
    ax.set_xlabel("estimate / card value (red: moved)", fontsize=FONT_PT)


def _table(ax: Axes, title: str, columns: Sequence[str], rows: Sequence[Sequence[str]]) -> Any:
    ax.axis("off")
    ax.set_title(title, fontsize=9, loc="left")
    if not rows:
        ax.text(0.0, 0.5, "none", fontsize=FONT_PT)
        return None
    # Stretched over its axes: every row on the page, however many.
    whole = Bbox.from_bounds(0, 0, 1, 1)
    table = ax.table(cellText=rows, colLabels=columns, cellLoc="center", bbox=whole)
    table.auto_set_font_size(False)
    table.set_fontsize(7.5)
    return table


def _sigma(value: float | None, digits: str) -> str:
    return "" if value is None else format(value, digits)


def modes_table(ax: Axes, look: QuickLook) -> None:
    columns = ["source", "ωn, rad/s", "± 1 sigma", "ζ", "± 1 sigma", "roll pole", "method",
               "fit quality"]  # fmt: skip
    rows = [
        [m.source, f"{m.wn_radps:.3f}", _sigma(m.wn_sigma_radps, ".3f"), f"{m.zeta:.3f}",
         _sigma(m.zeta_sigma, ".3f"), _sigma(m.roll_pole_radps, ".3f"), m.method,
         f"{m.quality:.3f}"]
        for m in look.modes
    ]  # fmt: skip
    title = f"Modes, input {look.input}, response {look.channel}" if look.modes else "Modes"
    _table(ax, title, columns, rows)


def derivative_table(ax: Axes, look: QuickLook) -> None:
    """The derivatives' numbers behind the bars."""
    if not look.identified:
        ax.axis("off")
        return
    columns = ["derivative", "card", "estimate", "2-sigma", "moved"]
    rows = [
        [d.name, f"{d.card:.5g}", f"{d.estimate:.5g}", f"{d.bound_2sigma:.2g}",
         "<< wrong" if d.moved else ""]
        for d in look.derivatives
    ]  # fmt: skip
    table = _table(ax, "Derivatives: the card's and the estimate", columns, rows)
    for (r, c), cell in table.get_celld().items():
        if r > 0 and c == 4 and cell.get_text().get_text():
            cell.set_facecolor(FAILED_FILL)


def verdict_table(ax: Axes, verdicts: Sequence[Mapping[str, Any]]) -> None:
    """The channels' verdicts on the primary prediction (``report.maneuver.verdicts``)."""
    columns = ["channel", "verdict", "excited", "Theil's U", "noise rms"]
    rows = [
        [v["channel"], v["verdict"] or "-", "yes" if v["excited"] else "no",
         "" if v["tic"] is None else f"{v['tic']:.3f}",
         "" if v["noise_rms"] is None else f"{v['noise_rms']:.2g}"]
        for v in verdicts
    ]  # fmt: skip
    source = verdicts[0]["source"] if verdicts else ""
    table = _table(ax, f"Verdicts on the {source} prediction", columns, rows)
    if table is None:
        return
    for (r, c), cell in table.get_celld().items():
        text = cell.get_text().get_text()
        if r > 0 and c == 1 and text == DISAGREES:
            cell.set_facecolor(FAILED_FILL)
        elif r > 0 and c == 1 and text == NOT_EXCITED:
            cell.get_text().set_color(QUIET_COLOUR)
