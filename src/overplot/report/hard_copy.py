"""Hard copies: a PDF of one maneuver, as the paper's laser printer produced "shortly after the
test maneuver is completed", surface rates included.

Page 1 gives the test point, the models, the initialization values, the agreement table and
the events (``summary_page``); page 2 the quick look (``quicklook_page``); then every paired
channel overplotted above its residual, and last the surfaces (``time_history``). Detector
events are shaded on every trace they concern (``events``). Every page carries a header with
the aircraft, the test point, the maneuver number and its time.

Names (one rule for ``serve``, ``demo`` and ``replay``): a session is ``<UTC start>-<test
point>`` (``session_name``), its recording folder is so named and each of its hard copies is
``<session>-maneuver-NNN.pdf`` (``hard_copy_name``). A PDF is written under a hidden name and
then given its final one (``overplot.paths.write_file``): a file of a session takes the first
free name and never replaces one; a file the user named (``--out``, ``--report``) is replaced
whole.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # files only: no display is needed or wanted

import matplotlib.pyplot as plt
from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure

from overplot.paths import write_file
from overplot.report.events import event_legend
from overplot.report.maneuver import ManeuverRecord
from overplot.report.quicklook_page import draw_quick_look
from overplot.report.style import PAGE_SIZE_IN
from overplot.report.summary_page import draw_summary
from overplot.report.time_history import channel_pages, draw_channels, draw_surfaces

SESSION_STAMP = "%Y%m%dT%H%M%SZ"  # UTC, sortable, no characters a file system refuses


def session_name(testpoint: str, *, at_s: float | None = None) -> str:
    """The name of a session of ``testpoint`` started at ``at_s`` (Unix time, s; None: now):
    ``<UTC stamp>-<test point>``, the name of its recording and the start of its hard copies'."""
    return f"{time.strftime(SESSION_STAMP, time.gmtime(at_s))}-{testpoint}"


def hard_copy_name(session: str, number: int) -> str:
    """The file name of maneuver ``number``'s hard copy in the session ``session``."""
    return f"{session}-maneuver-{number:03d}.pdf"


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


def write_hard_copy(record: ManeuverRecord, path: str | Path, *, replace: bool = True) -> Path:
    """Write the PDF of one maneuver; returns its path (``write_hard_copies``)."""
    return write_hard_copies([record], path, replace=replace)


def write_hard_copies(
    records: Sequence[ManeuverRecord], path: str | Path, *, replace: bool = True
) -> Path:
    """Write the PDF of one or more maneuvers, one after the other, whole or not at all;
    returns its path: ``path`` itself with ``replace`` (a file the user named), else the first
    free name from ``path`` on (a file of a session: none is ever replaced)."""
    if not records:
        raise ValueError("no maneuver to print")

    def draw(partial: Path) -> None:
        with PdfPages(partial) as pdf:
            for record in records:
                _maneuver_pages(pdf, record)
            info = pdf.infodict()
            numbers = ", ".join(str(r.number) for r in records)
            info["Title"] = f"{records[0].testpoint} maneuvers {numbers}"
            info["Subject"] = "overplot hard copy"

    return write_file(path, draw, replace=replace)
