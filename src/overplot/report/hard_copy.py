"""Hard copies: a PDF of one maneuver, as the paper's laser printer produced "shortly after the
test maneuver is completed", surface rates included.

Page 1 gives the test point, the models, the initialization values, the agreement table and
the events (``summary_page``); page 2 the quick look (``quicklook_page``); then every paired
channel overplotted above its residual, and last the surfaces (``time_history``). Detector
events are shaded on every trace they concern (``events``). Every page carries a header with
the aircraft, the test point, the maneuver number and its time.
"""

from __future__ import annotations

from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # files only: no display is needed or wanted

import matplotlib.pyplot as plt
from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure

from overplot.report.events import event_legend
from overplot.report.maneuver import ManeuverRecord
from overplot.report.quicklook_page import draw_quick_look
from overplot.report.style import PAGE_SIZE_IN
from overplot.report.summary_page import draw_summary
from overplot.report.time_history import channel_pages, draw_channels, draw_surfaces


def hard_copy_name(record: ManeuverRecord) -> str:
    return f"{record.testpoint}-maneuver-{record.number:03d}.pdf"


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


def _maneuver_pages(pdf: Any, record: ManeuverRecord) -> None:  # a PdfPages (untyped)
    """Summary, quick look, the channels' pages, the surfaces: one figure a page."""
    chunks = channel_pages(record)
    pages = 3 + len(chunks)
    for n in range(1, pages + 1):
        fig = plt.figure(figsize=PAGE_SIZE_IN)
        _header(fig, record, n, pages)
        if n == 1:
            draw_summary(fig, record)
        elif n == 2:
            draw_quick_look(fig, record)
        else:
            event_legend(fig)
            if n < pages:
                draw_channels(fig, record, chunks[n - 3])
            else:
                draw_surfaces(fig, record, record.limits)
        pdf.savefig(fig)
        plt.close(fig)


def write_hard_copy(record: ManeuverRecord, path: str | Path) -> Path:
    """Write the PDF of one maneuver; returns its path."""
    return write_hard_copies([record], path)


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
