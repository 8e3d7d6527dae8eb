"""Detector events on the hard copy: shaded on the traces they concern, with a legend, and
listed on the summary page (a demand past a limit, ``compare.saturation.DEMAND_KINDS``, only
listed: it adds words to its limit's shaded span)."""

from __future__ import annotations

import matplotlib.patches
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from overplot.compare.saturation import DEMAND_KINDS
from overplot.record import EventEntry
from overplot.report.maneuver import ManeuverRecord
from overplot.report.style import EVENT_COLOURS


def event_legend(fig: Figure) -> None:
    x = 0.45
    fig.text(0.35, 0.955, "shaded:", fontsize=7.5, va="center")
    for kind, colour in EVENT_COLOURS.items():
        if kind == "stale" or kind in DEMAND_KINDS:  # a demand is listed, not shaded
            continue
        fig.patches.append(
            matplotlib.patches.Rectangle(
                (x, 0.948), 0.012, 0.014, color=colour, alpha=0.5, transform=fig.transFigure
            )
        )
        fig.text(x + 0.016, 0.955, kind.replace("_", " "), fontsize=7.5, va="center")
        x += 0.11


def shade_events(ax: Axes, record: ManeuverRecord, channel: str | None) -> None:
    """Shade the events on ``channel`` (and those on every channel, ``*``); every event
    when ``channel`` is None. An event still open runs to the maneuver's end."""
    for event in record.events:
        if channel is not None and event.channel not in (channel, "*"):
            continue
        if event.kind in DEMAND_KINDS:  # its span is its limit event's, shaded already
            continue
        t1 = event.t_end if event.t_end is not None else record.t_end
        ax.axvspan(
            event.t_start, t1, color=EVENT_COLOURS.get(event.kind, "#cccccc"), alpha=0.25, lw=0
        )


def event_lines(events: list[EventEntry]) -> list[str]:
    """The summary page's list: one line an event, ``none`` when there were none."""
    if not events:
        return ["  none"]
    lines = []
    for e in events:
        end = "open" if e.t_end is None else f"{e.t_end:.3f}"
        lines.append(f"  {e.kind:<16} {e.channel:<14} {e.t_start:.3f} to {end} s  {e.detail}")
    return lines
