"""The hard copy's first page: the models, the initialization values, the events and the
agreement table of every compared channel and source."""

from __future__ import annotations

import math

from matplotlib.figure import Figure

from overplot.compare.maneuver import describe_ending
from overplot.compare.metrics import DISAGREES, NOT_EXCITED
from overplot.report.events import event_lines
from overplot.report.maneuver import ManeuverRecord

SCORE_HEADINGS = ("verdict", "U", "rms", "noise", "max")
FAILED_FILL = "#f4c7c3"
QUIET_COLOUR = "#777777"  # a channel not excited: nothing judged, printed grey
TABLE_TOP, TABLE_BOTTOM, MIN_TABLE_HEIGHT = 0.47, 0.05, 0.2  # fractions of the page height


def summary_text(record: ManeuverRecord) -> list[str]:
    lines = [f"Maneuver {record.number}: {describe_ending(record.halted_by)}", "", "Models"]
    for axis, card in record.cards.items():
        condition = ", ".join(f"{k} {v:.4g}" for k, v in card.condition.items())
        lines.append(
            f"  {axis}: {card.drive}-driven, {len(card.model.states)} states, "
            f"dt {card.dt_s} s; in {', '.join(card.model.inputs)}; {condition}"
        )
        lines.append(f"     {card.provenance.get('method', '')}")
    lines.append("")
    lines.append("Initialization (trim captured from the flight data)")
    trim = list(record.trim.items())
    for i in range(0, len(trim), 4):
        lines.append("  " + "   ".join(f"{k} {v:.4g}" for k, v in trim[i : i + 4]))
    lines.append("")
    lines.append("Events")
    lines += event_lines(record.events, record.markers)
    return lines


def agreement_rows(record: ManeuverRecord) -> tuple[list[str], list[list[str]]]:
    """The table's column headings and rows: per channel, each source's verdict, then U,
    rms, noise and max error; U is blank where the channel was not excited (a U of noise
    says nothing), and the verdict is ``-`` from a recording made before verdicts."""
    rows = []
    for channel in record.compared:
        row = [channel]
        for source in record.predicted:
            m = record.score(source, channel)
            if m is None:
                row += [""] * len(SCORE_HEADINGS)
                continue
            judged = m.verdict != NOT_EXCITED
            row += [
                m.verdict or "-",
                f"{m.tic:.3f}" if judged and math.isfinite(m.tic) else "",
                f"{m.rms:.3g}",
                f"{m.noise_rms:.2g}" if math.isfinite(m.noise_rms) else "",
                f"{m.max_abs:.3g}",
            ]
        rows.append(row)
    columns = ["channel"] + [f"{s} {h}" for s in record.predicted for h in SCORE_HEADINGS]
    return columns, rows


def draw_summary(fig: Figure, record: ManeuverRecord) -> None:
    text = fig.text(
        0.03, 0.93, "\n".join(summary_text(record)), fontsize=8, va="top", family="monospace"
    )
    columns, rows = agreement_rows(record)
    # The table starts under the text, however many events it lists (its title clear of them).
    text_bottom = text.get_window_extent().transformed(fig.transFigure.inverted()).y0
    top = max(min(TABLE_TOP, text_bottom - 0.05), TABLE_BOTTOM + MIN_TABLE_HEIGHT)
    ax = fig.add_axes((0.03, TABLE_BOTTOM, 0.94, top - TABLE_BOTTOM))
    ax.axis("off")
    ax.set_title(
        "Agreement: the verdict against the tolerance widened by the measured noise; Theil's U,"
        " rms and max error of measured minus predicted",
        fontsize=9,
        loc="left",
    )
    table = ax.table(cellText=rows, colLabels=columns, loc="upper left", cellLoc="center")
    table.auto_set_font_size(False)
    table.set_fontsize(7.5)
    table.scale(1.0, 1.25)
    for (r, _), cell in table.get_celld().items():
        text = cell.get_text()
        if r > 0 and text.get_text() == DISAGREES:
            cell.set_facecolor(FAILED_FILL)
        elif r > 0 and text.get_text() == NOT_EXCITED:
            text.set_color(QUIET_COLOUR)
