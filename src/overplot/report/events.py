"""Detector events on the hard copy: shaded on the traces they concern, with a legend, and
listed on the summary page (a demand past a limit, ``compare.saturation.DEMAND_KINDS``, only
listed: it adds words to its limit's shaded span). The engineers' markers: a vertical line
with its text on every plot, and listed with the events."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.patches
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from overplot.compare.saturation import DEMAND_KINDS
from overplot.record import EventEntry, MarkerEntry
from overplot.report.maneuver import ManeuverRecord
from overplot.report.style import EVENT_COLOURS, MARKER_COLOUR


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


def draw_markers(ax: Axes, record: ManeuverRecord, *, label: bool = True) -> None:
    """A vertical line at each marker, its text at the top of the plot (``label``)."""
    for marker in record.markers:
        ax.axvline(marker.t, color=MARKER_COLOUR, lw=0.9, ls="-")
        if label:
            ax.text(
                marker.t,
                1.0,
                f" {marker.text}",
                transform=ax.get_xaxis_transform(),
                color=MARKER_COLOUR,
                fontsize=6.5,
                va="top",
                ha="left",
                clip_on=True,
            )


def event_lines(events: list[EventEntry], markers: Sequence[MarkerEntry] = ()) -> list[str]:
    """The summary page's list: one line an event, then one a marker; ``none`` when there
    were none."""
    if not events and not markers:
        return ["  none"]
    lines = [f"  {'marker':<16} {'':<14} {m.t:.3f} s          {m.text}" for m in markers]
    for e in events:
        end = "open" if e.t_end is None else f"{e.t_end:.3f}"
        lines.append(f"  {e.kind:<16} {e.channel:<14} {e.t_start:.3f} to {end} s  {e.detail}")
    return lines
