"""The hard copy's time-history pages: every paired channel overplotted (flight, linear,
nonlinear) above its residual with the tolerance band, and the surfaces with their position
limits beside their rates with the rate limits."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from matplotlib.figure import Figure

from overplot.channels import SURFACES
from overplot.lti.card import SurfaceLimits
from overplot.report.events import draw_markers, shade_events
from overplot.report.maneuver import ManeuverRecord
from overplot.report.style import BAND, COLOURS, LIMIT_COLOUR

CHANNELS_PER_PAGE = 4


def channel_pages(record: ManeuverRecord) -> list[list[str]]:
    """The compared channels, ``CHANNELS_PER_PAGE`` a page."""
    channels = record.compared
    return [channels[i : i + CHANNELS_PER_PAGE] for i in range(0, len(channels), CHANNELS_PER_PAGE)]


def draw_channels(fig: Figure, record: ManeuverRecord, channels: Sequence[str]) -> None:
    rows = len(channels)
    grid = fig.add_gridspec(rows * 3, 1, left=0.07, right=0.98, top=0.94, bottom=0.06, hspace=0.3)
    for i, channel in enumerate(channels):
        ax = fig.add_subplot(grid[3 * i : 3 * i + 2, 0])
        res = fig.add_subplot(grid[3 * i + 2, 0], sharex=ax)
        measured = record.flight[channel]
        ax.plot(record.t, measured, color=COLOURS["flight"], lw=1.0, label="flight")
        for source, values in record.predicted.items():
            if channel in values:
                colour = COLOURS.get(source, COLOURS["other"])
                ax.plot(record.t, values[channel], color=colour, lw=1.0, label=source)
                res.plot(record.t, measured - values[channel], color=colour, lw=0.8)
        band = record.tolerances.get(channel)
        if band is not None:
            res.axhspan(-band, band, color=BAND.colour, alpha=BAND.fill_alpha, lw=0)
        shade_events(ax, record, channel)
        shade_events(res, record, channel)
        draw_markers(ax, record)
        draw_markers(res, record, label=False)
        ax.set_ylabel(f"{channel}\n(Δ from trim)", fontsize=7.5)
        res.set_ylabel("residual", fontsize=7)
        ax.tick_params(labelsize=7, labelbottom=False)
        res.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
        res.grid(alpha=0.3)
        if i == 0:
            ax.legend(fontsize=7, loc="upper right", ncol=3)
        if i == rows - 1:
            res.set_xlabel("source time (s)", fontsize=8)


def draw_surfaces(fig: Figure, record: ManeuverRecord, limits: Mapping[str, SurfaceLimits]) -> None:
    # The aircraft's own surfaces, those the flight or its rates carry (the demo's elevator,
    # aileron, rudder; the x29like's canard, flap, strake besides), in the channels' order.
    surfaces = [s for s in SURFACES if s in record.rates or s in record.flight]
    grid = fig.add_gridspec(
        len(surfaces), 2, left=0.07, right=0.98, top=0.92, bottom=0.08, hspace=0.35, wspace=0.2
    )
    for i, surface in enumerate(surfaces):
        pos = fig.add_subplot(grid[i, 0])
        rate = fig.add_subplot(grid[i, 1], sharex=pos)
        limit = limits.get(surface)
        if surface in record.flight:
            pos.plot(
                record.t,
                record.flight[surface] + record.trim.get(surface, 0.0),
                color=COLOURS["flight"],
                lw=1.0,
            )
        if limit is not None:
            for bound in (limit.min, limit.max):
                pos.axhline(bound, color=LIMIT_COLOUR, ls="--", lw=0.8)
        if surface in record.rates:
            rate.plot(
                record.t - record.rate_delay_s,
                record.rates[surface],
                color=COLOURS["flight"],
                lw=1.0,
            )
        if limit is not None and limit.rate_dps:
            for sign in (-1, 1):
                rate.axhline(sign * limit.rate_dps, color=LIMIT_COLOUR, ls="--", lw=0.8)
        for ax in (pos, rate):
            shade_events(ax, record, surface)
            draw_markers(ax, record, label=ax is pos)
            ax.grid(alpha=0.3)
            ax.tick_params(labelsize=7)
        pos.set_ylabel(f"{surface}\nposition (deg)", fontsize=7.5)
        rate.set_ylabel("rate (deg/s)", fontsize=7.5)
        if i == len(surfaces) - 1:
            pos.set_xlabel("source time (s)", fontsize=8)
            rate.set_xlabel("source time (s)", fontsize=8)
    fig.text(
        0.07, 0.927, "Surfaces: measured positions and rates; dashed, the card's limits", fontsize=9
    )
