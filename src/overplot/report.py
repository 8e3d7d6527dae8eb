"""Hard copies: a PDF of one maneuver, as the paper's laser printer produced "shortly after the
test maneuver is completed", surface rates included.

Page 1 gives the test point, the models, the initialization values, the agreement table and
the events; page 2 the quick look (frequency and damping per source, and for a lateral
maneuver the derivatives an output-error fit finds wrong); then every paired channel
overplotted (flight, linear, nonlinear) above its residual with the tolerance band; last
the surfaces with their position limits and their rates with the rate limits. Detector
events are shaded on every trace they concern. Every page carries a header with the
aircraft, the test point, the maneuver number and its time.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import matplotlib
import matplotlib.patches

matplotlib.use("Agg")  # files only: no display is needed or wanted

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure

from overplot.compare.replay import PREROLL_S, ManeuverResult
from overplot.palette import EVENT_COLOURS
from overplot.palette import TRACE_COLOURS as COLOURS
from overplot.quicklook_page import draw_quick_look
from overplot.record import Recording

STYLES = {"linear": "-", "nonlinear": "--"}  # dashed: the flight shows through where they agree
PAGE_SIZE_IN = (11.69, 8.27)  # A4 landscape
CHANNELS_PER_PAGE = 4


@dataclass
class ManeuverRecord:
    """Everything a hard copy shows of one maneuver, from a live session or a recording."""

    aircraft: str
    testpoint: str
    number: int
    t_start: float
    t_end: float
    halted_by: str
    t: np.ndarray
    flight: dict[str, np.ndarray]
    predicted: dict[str, dict[str, np.ndarray]]
    rates: dict[str, np.ndarray]
    rate_delay_s: float
    events: list[dict[str, Any]]
    metrics: dict[str, dict[str, dict[str, Any]]]
    trim: dict[str, float]
    cards: dict[str, dict[str, Any]]
    tolerances: dict[str, float] = field(default_factory=dict)  # band per channel
    quick_look: list[str] | None = None  # worked out once, for the hard copy and the page


def _tolerance_bands(
    cards: Mapping[str, Mapping[str, Any]], metrics: Mapping[str, Mapping[str, Mapping[str, Any]]]
) -> dict[str, float]:
    bands: dict[str, float] = {}
    for per in metrics.values():
        for channel, m in per.items():
            band = m.get("tolerance")
            if band is not None and math.isfinite(band):
                bands[channel] = band
    return bands


def from_result(result: ManeuverResult) -> ManeuverRecord:
    """The hard-copy record of a maneuver that has just ended in a live session."""
    session = result.session
    frames = result.paired
    m = result.maneuver
    cards = {axis: card.to_dict() for axis, card in session.cards.items()}
    return ManeuverRecord(
        aircraft=next(iter(session.cards.values())).provenance.get("aircraft", "?"),
        testpoint=session.testpoint,
        number=m.number,
        t_start=m.t_start,
        t_end=m.t_end if m.t_end is not None else (frames[-1].t_s if frames else m.t_start),
        halted_by=m.halted_by,
        t=np.array([p.t_s for p in frames]),
        flight={
            c: np.array([p.flight.get(c, np.nan) for p in frames]) for c in session.flight_channels
        },
        predicted={
            s: {
                c: np.array([p.predicted.get(s, {}).get(c, np.nan) for p in frames])
                for c in session.channels
            }
            for s in session.sources
        },
        rates={
            s: np.array([p.rates_dps.get(s, np.nan) for p in frames]) for s in session.rate_surfaces
        },
        rate_delay_s=session.rate_delay_s,
        events=[e.to_dict() for e in result.events],
        metrics=result.metrics,
        trim=dict(session.trim),
        cards=cards,
        tolerances=_tolerance_bands(cards, result.metrics),
    )


def from_recording(recording: Recording, number: int) -> ManeuverRecord:
    """The hard-copy record of maneuver ``number`` of a recording."""
    maneuvers = {e["number"]: e for e in recording.entries("maneuver")}
    if number not in maneuvers:
        raise KeyError(f"the recording has no maneuver {number}; it has {sorted(maneuvers)}")
    entry = maneuvers[number]
    session = (recording.entries("session") or [{}])[-1]
    paired = recording.paired
    # The maneuver's frames and its pre-roll, as the live hard copy has them.
    keep = (paired["t"] >= entry["t_start"] - PREROLL_S - 1e-9) & (
        paired["t"] <= entry["t_end"] + 1e-9
    )
    channels, sources = session.get("channels", []), session.get("sources", [])
    inits = [
        a
        for a in recording.entries("action")
        if a.get("action") == "initialize" and a["t"] <= entry["t_start"]
    ]
    events = [
        e
        for e in recording.entries("event")
        if e["t_start"] <= entry["t_end"] and (e["t_end"] or math.inf) >= entry["t_start"]
    ]
    cards = session.get("cards", {})
    metrics = entry.get("metrics", {})
    first: dict[str, Any] = next(iter(cards.values()), {})
    return ManeuverRecord(
        aircraft=first.get("provenance", {}).get("aircraft", "?"),
        testpoint=session.get("testpoint", "?"),
        number=number,
        t_start=entry["t_start"],
        t_end=entry["t_end"],
        halted_by=entry.get("halted_by", ""),
        t=paired["t"][keep],
        flight={
            k.removeprefix("flight."): v[keep] for k, v in paired.items() if k.startswith("flight.")
        },
        predicted={
            s: {c: paired[f"{s}.{c}"][keep] for c in channels if f"{s}.{c}" in paired}
            for s in sources
        },
        rates={
            k.removeprefix("rate."): v[keep] for k, v in paired.items() if k.startswith("rate.")
        },
        rate_delay_s=0.05,
        events=events,
        metrics=metrics,
        trim=inits[-1]["trim"] if inits else {},
        cards=cards,
        tolerances=_tolerance_bands(cards, metrics),
    )


# -- drawing ----------------------------------------------------------------------------------
def _header(fig: Figure, record: ManeuverRecord, page: int, pages: int) -> None:
    fig.text(
        0.01,
        0.985,
        f"overplot hard copy — aircraft {record.aircraft} — test point "
        f"{record.testpoint} — maneuver {record.number}, {record.t_start:.2f} to "
        f"{record.t_end:.2f} s ({record.halted_by})",
        fontsize=9,
        va="top",
        weight="bold",
    )
    stamp = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    fig.text(
        0.99, 0.985, f"page {page} of {pages} — printed {stamp}", fontsize=8, va="top", ha="right"
    )


def _event_legend(fig: Figure) -> None:
    x = 0.45
    fig.text(0.35, 0.955, "shaded:", fontsize=7.5, va="center")
    for kind, colour in EVENT_COLOURS.items():
        if kind == "stale":
            continue
        fig.patches.append(
            matplotlib.patches.Rectangle(
                (x, 0.948), 0.012, 0.014, color=colour, alpha=0.5, transform=fig.transFigure
            )
        )
        fig.text(x + 0.016, 0.955, kind.replace("_", " "), fontsize=7.5, va="center")
        x += 0.11


def _shade_events(ax: Any, record: ManeuverRecord, channel: str | None) -> None:
    for event in record.events:
        if channel is not None and event["channel"] not in (channel, "*"):
            continue
        t1 = event["t_end"] if event["t_end"] is not None else record.t_end
        ax.axvspan(
            event["t_start"],
            t1,
            color=EVENT_COLOURS.get(event["kind"], "#cccccc"),
            alpha=0.25,
            lw=0,
        )


def _summary_page(fig: Figure, record: ManeuverRecord) -> None:
    lines = ["Models"]
    for axis, card in record.cards.items():
        condition = ", ".join(f"{k} {v:.4g}" for k, v in card.get("condition", {}).items())
        lines.append(
            f"  {axis}: {card.get('drive')}-driven, {len(card.get('states', []))} states, "
            f"dt {card.get('dt_s')} s; in {', '.join(card.get('inputs', []))}; {condition}"
        )
        lines.append(f"     {card.get('provenance', {}).get('method', '')}")
    lines.append("")
    lines.append("Initialization (trim captured from the flight data)")
    trim = list(record.trim.items())
    for i in range(0, len(trim), 4):
        lines.append("  " + "   ".join(f"{k} {v:.4g}" for k, v in trim[i : i + 4]))
    lines.append("")
    lines.append("Events")
    for e in record.events or [
        {"kind": "none", "channel": "", "t_start": math.nan, "t_end": None, "detail": ""}
    ]:
        end = "open" if e["t_end"] is None else f"{e['t_end']:.3f}"
        lines.append(
            f"  {e['kind']:<16} {e['channel']:<14} {e['t_start']:.3f} to {end} s  "
            f"{e.get('detail', '')}"
        )
    fig.text(0.03, 0.93, "\n".join(lines), fontsize=8, va="top", family="monospace")
    rows = []
    for channel in [c for c in record.flight if any(c in v for v in record.predicted.values())]:
        row = [channel]
        for source in record.predicted:
            m = record.metrics.get(source, {}).get(channel)
            if m is None:
                row += ["", "", "", ""]
                continue
            within = "yes" if m["within_tolerance"] else "NO"
            if m.get("tolerance") is None or not math.isfinite(m.get("tolerance") or math.inf):
                within = "-"
            row += [f"{m['tic']:.3f}", f"{m['rms']:.3g}", f"{m['max_abs']:.3g}", within]
        rows.append(row)
    columns = ["channel"] + [
        f"{s} {h}" for s in record.predicted for h in ("U", "rms", "max", "tol")
    ]
    ax = fig.add_axes((0.03, 0.05, 0.94, 0.42))
    ax.axis("off")
    ax.set_title(
        "Agreement (Theil's U, rms and max error of measured minus predicted, within tolerance)",
        fontsize=9,
        loc="left",
    )
    table = ax.table(cellText=rows, colLabels=columns, loc="upper left", cellLoc="center")
    table.auto_set_font_size(False)
    table.set_fontsize(7.5)
    table.scale(1.0, 1.25)
    for (r, _), cell in table.get_celld().items():
        if r > 0 and cell.get_text().get_text() == "NO":
            cell.set_facecolor("#f4c7c3")


def _channel_axes(fig: Figure, record: ManeuverRecord, channels: Sequence[str]) -> None:
    rows = len(channels)
    grid = fig.add_gridspec(rows * 3, 1, left=0.07, right=0.98, top=0.94, bottom=0.06, hspace=0.3)
    for i, channel in enumerate(channels):
        ax = fig.add_subplot(grid[3 * i : 3 * i + 2, 0])
        res = fig.add_subplot(grid[3 * i + 2, 0], sharex=ax)
        measured = record.flight[channel]
        ax.plot(record.t, measured, color=COLOURS["flight"], lw=1.0, label="flight")
        for source, values in record.predicted.items():
            if channel in values:
                ax.plot(
                    record.t,
                    values[channel],
                    color=COLOURS.get(source, "green"),
                    lw=1.0,
                    label=source,
                )
                res.plot(
                    record.t, measured - values[channel], color=COLOURS.get(source, "green"), lw=0.8
                )
        band = record.tolerances.get(channel)
        if band is not None:
            res.axhspan(-band, band, color="#2ca02c", alpha=0.12, lw=0)
        _shade_events(ax, record, channel)
        _shade_events(res, record, channel)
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


def _surface_axes(
    fig: Figure, record: ManeuverRecord, limits: Mapping[str, Mapping[str, Any]]
) -> None:
    surfaces = [
        s
        for s in ("elevator_deg", "aileron_deg", "rudder_deg")
        if s in record.rates or s in record.flight
    ]
    grid = fig.add_gridspec(
        len(surfaces), 2, left=0.07, right=0.98, top=0.92, bottom=0.08, hspace=0.35, wspace=0.2
    )
    for i, surface in enumerate(surfaces):
        pos = fig.add_subplot(grid[i, 0])
        rate = fig.add_subplot(grid[i, 1], sharex=pos)
        limit = limits.get(surface, {})
        if surface in record.flight:
            pos.plot(
                record.t,
                record.flight[surface] + record.trim.get(surface, 0.0),
                color=COLOURS["flight"],
                lw=1.0,
            )
        for bound in (limit.get("min"), limit.get("max")):
            if bound is not None:
                pos.axhline(bound, color="#d62728", ls="--", lw=0.8)
        if surface in record.rates:
            rate.plot(
                record.t - record.rate_delay_s,
                record.rates[surface],
                color=COLOURS["flight"],
                lw=1.0,
            )
        if limit.get("rate_dps"):
            for sign in (-1, 1):
                rate.axhline(sign * limit["rate_dps"], color="#d62728", ls="--", lw=0.8)
        for ax in (pos, rate):
            _shade_events(ax, record, surface)
            ax.grid(alpha=0.3)
            ax.tick_params(labelsize=7)
        pos.set_ylabel(f"{surface}\nposition (deg)", fontsize=7.5)
        rate.set_ylabel("rate (deg/s)", fontsize=7.5)
        if i == len(surfaces) - 1:
            pos.set_xlabel("source time (s)", fontsize=8)
            rate.set_xlabel("source time (s)", fontsize=8)
    fig.text(
        0.07, 0.945, "Surfaces: measured positions and rates; dashed, the card's limits", fontsize=9
    )


def write_hard_copy(record: ManeuverRecord, path: str | Path) -> Path:
    """Write the PDF of one maneuver; returns its path."""
    return write_hard_copies([record], path)


def _maneuver_pages(pdf: Any, record: ManeuverRecord) -> None:  # a PdfPages (untyped)
    channels = [c for c in record.flight if any(c in v for v in record.predicted.values())]
    chunks = [
        channels[i : i + CHANNELS_PER_PAGE] for i in range(0, len(channels), CHANNELS_PER_PAGE)
    ]
    limits: dict[str, Any] = {}
    for card in record.cards.values():
        limits |= card.get("limits", {})
    pages = 3 + len(chunks)
    fig = plt.figure(figsize=PAGE_SIZE_IN)
    _header(fig, record, 1, pages)
    _summary_page(fig, record)
    pdf.savefig(fig)
    plt.close(fig)
    fig = plt.figure(figsize=PAGE_SIZE_IN)
    _header(fig, record, 2, pages)
    draw_quick_look(fig, record)
    pdf.savefig(fig)
    plt.close(fig)
    for n, chunk in enumerate(chunks, start=3):
        fig = plt.figure(figsize=PAGE_SIZE_IN)
        _header(fig, record, n, pages)
        _event_legend(fig)
        _channel_axes(fig, record, chunk)
        pdf.savefig(fig)
        plt.close(fig)
    fig = plt.figure(figsize=PAGE_SIZE_IN)
    _header(fig, record, pages, pages)
    _event_legend(fig)
    _surface_axes(fig, record, limits)
    pdf.savefig(fig)
    plt.close(fig)


def write_hard_copies(records: Sequence[ManeuverRecord], path: str | Path) -> Path:
    """Write the PDF of one or more maneuvers, one after the other; returns its path."""
    if not records:
        raise ValueError("no maneuver to print")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with PdfPages(path) as pdf:
        for record in records:
            _maneuver_pages(pdf, record)
        info = pdf.infodict()
        info["Title"] = (
            f"{records[0].testpoint} maneuvers {', '.join(str(r.number) for r in records)}"
        )
        info["Subject"] = "overplot hard copy"
    return path


def maneuver_numbers(recording: Recording) -> list[int]:
    return sorted(e["number"] for e in recording.entries("maneuver"))


def hard_copy_name(record: ManeuverRecord) -> str:
    return f"{record.testpoint}-maneuver-{record.number:03d}.pdf"
