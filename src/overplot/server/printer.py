"""The printer: each maneuver's quick look and hard copy (PDF), drawn in a process of its own.

Matplotlib and the output-error fit hold the interpreter for a second a maneuver, which in a
thread would stall the 40 Hz loop that serves the viewers. The process runs at a lower
priority (``PRINTER_NICENESS``), so that on a machine short of cores the live loop (and the
viewers' browsers) come first: its start (seconds of imports) and each PDF wait for idle time.
A hard copy is written by the one writer of ``report`` (under a hidden name, given its final
name when complete, never replacing a file), so the list of hard copies never offers a
half-written file and a printer killed mid-print leaves none. The process ends when its
parent does, however that ends (a SIGKILLed server left its printer running for hours).
"""

from __future__ import annotations

import logging
import os
import threading
from concurrent.futures import Future, ProcessPoolExecutor
from multiprocessing import get_context, parent_process
from multiprocessing.process import BaseProcess
from pathlib import Path

from overplot.report import ManeuverRecord, quick_look, verdicts, write_hard_copy
from overplot.server import messages

log = logging.getLogger(__name__)

PRINTER_NICENESS = 10

Printed = tuple[Path | None, bytes]  # the hard copy written (None: none asked), the quick look


class Printer:
    """One printer process; ``submit`` queues a maneuver, ``quick_looks`` collects what is
    done, in the event loop, without waiting."""

    def __init__(self) -> None:
        self._pool = ProcessPoolExecutor(
            max_workers=1, mp_context=get_context("spawn"), initializer=_started
        )
        self.jobs: list[Future[Printed]] = []  # every maneuver submitted, in order
        self._unsent: list[Future[Printed]] = []

    def submit(self, record: ManeuverRecord, path: Path | None) -> Future[Printed]:
        """Queue ``record``'s quick look and, with a ``path``, its hard copy there."""
        job = self._pool.submit(print_maneuver, record, path)
        self.jobs.append(job)
        self._unsent.append(job)
        return job

    def quick_looks(self) -> list[bytes]:
        """The ``quicklook`` messages of the jobs finished since the last call (a job that
        failed has none: the printer logged why)."""
        done = [job for job in self._unsent if job.done()]
        for job in done:
            self._unsent.remove(job)
        return [job.result()[1] for job in done if job.exception() is None]

    def shutdown(self) -> None:
        """Wait for the jobs queued, then stop the process."""
        self._pool.shutdown(wait=True)


def _started() -> None:
    """In the printer process, first: yield the processor to the live display, and end with
    the parent. Its pool's queues do not: the process holds both ends of their pipes, so it
    waits for work forever once its parent is gone."""
    os.nice(PRINTER_NICENESS)
    parent = parent_process()
    if parent is not None:  # always, in a process the pool started
        threading.Thread(target=_exit_with, args=(parent,), name="parent", daemon=True).start()


def _exit_with(parent: BaseProcess) -> None:
    """Wait for ``parent`` to end (its sentinel, a pipe it holds, reads EOF), then end at once:
    a hard copy half-written is under its hidden name, never shown."""
    parent.join()
    os._exit(1)


def print_maneuver(record: ManeuverRecord, path: Path | None) -> Printed:
    """The maneuver's quick look (the encoded message for the viewers) and, with a ``path``,
    its hard copy, under that name or the next free one (returned)."""
    found = quick_look(record)
    look = messages.quicklook(record.number, found.lines(), verdicts(record), found.as_message())
    if path is None:
        return None, look
    try:
        written = write_hard_copy(record, path, replace=False)
    except Exception:
        log.exception("display: the hard copy %s could not be written", path)
        raise
    log.info("display: hard copy %s written", written)
    return written, look
