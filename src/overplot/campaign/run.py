"""A campaign's flights on Dask (``dask.distributed``): each task one flight
(``campaign.flight.flight_rows``), so a worker holds one flight at a time; a local cluster of
processes by default, or an existing cluster's scheduler (``tcp://HOST:8786``), whose workers
must see the same files at the same paths (the campaign's paths are made absolute here).

A run stopped by SIGTERM closes its cluster as Ctrl-C does (the workers gone in seconds); a
run killed outright (SIGKILL) leaves no worker either: each local worker process ends when the
pipe its parent holds closes (``distributed``'s own watch, tested in
tests/campaign/test_processes.py).
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from overplot.bank.cache import cached_bank
from overplot.campaign.flight import FlightRun, flight_run
from overplot.campaign.plan import Campaign

DEFAULT_WORKERS = 2
CLOSE_TIMEOUT_S = 10  # a local cluster's close, bounded: a stopped run does not hang on it
TERMINATED_STATUS = 128 + signal.SIGTERM  # a shell's status of a process SIGTERM ended


def default_workers() -> int:
    """Two local workers, or fewer on a machine of one core."""
    return max(1, min(DEFAULT_WORKERS, os.cpu_count() or 1))


def model_bank(campaign: Campaign) -> Path:
    """The campaign's model bank folder: given, or built from its cards once and cached."""
    if campaign.models is not None:
        return campaign.models.resolve()
    assert campaign.cards is not None  # plan: one of the two
    text = campaign.cards.read_text(encoding="utf-8")
    return cached_bank(text, source=str(campaign.cards), prefix="campaign-bank").resolve()


def run_flights(
    campaign: Campaign,
    bank: Path,
    *,
    identify: bool = False,
    live: bool = False,
    nonlinear: bool = True,
    scheduler: str | None = None,
    workers: int | None = None,
    on_done: Callable[[str], None] | None = None,
) -> tuple[list[dict[str, Any]], dict[str, FlightRun]]:
    """Every flight's rows, in the campaign's order, and by flight its run (how it ran), run
    on Dask (on the batch path unless ``live``; ``nonlinear``: with the nonlinear
    prediction); ``on_done`` is told each flight's name as it completes (in that order)."""
    from dask.distributed import Client, LocalCluster, as_completed

    with _terminated_as_interrupted():
        if scheduler is not None:
            client = Client(scheduler, timeout="10s")  # type: ignore[no-untyped-call]
            cluster = None
        else:
            cluster = LocalCluster(  # type: ignore[no-untyped-call]
                n_workers=workers or default_workers(),
                threads_per_worker=1,  # one flight in memory per worker
                processes=True,
                dashboard_address=None,
                silence_logs=logging.ERROR,
            )
            client = Client(cluster)  # type: ignore[no-untyped-call]
        try:
            futures = {
                client.submit(
                    flight_run,
                    flight,
                    bank,
                    identify=identify,
                    live=live,
                    nonlinear=nonlinear,
                    key=f"flight-{k}-{flight.name}",
                ): flight.name
                for k, flight in enumerate(campaign.flights)
            }
            done: dict[str, FlightRun] = {}
            for future in as_completed(futures):  # type: ignore[no-untyped-call]
                # Released as soon as taken: a worker keeps a task's result while a client holds
                # its future, so holding them all kept every flight's rows in the workers' memory.
                name = futures.pop(future)
                done[name] = future.result()
                del future
                if on_done is not None:
                    on_done(name)
        finally:
            client.close()  # type: ignore[no-untyped-call]
            if cluster is not None:
                cluster.close(timeout=CLOSE_TIMEOUT_S)
    runs = {flight.name: done[flight.name] for flight in campaign.flights}
    return [row for run in runs.values() for row in run.rows], runs


@contextlib.contextmanager
def _terminated_as_interrupted() -> Iterator[None]:
    """SIGTERM, while in the block, raises SystemExit, as Ctrl-C raises KeyboardInterrupt, so
    that the run's ``finally`` closes its cluster (Python's default ends the process at once,
    leaving the workers to notice it). Only the main thread can take a signal."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _exit_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _exit_terminated(signum: int, frame: object) -> None:
    raise SystemExit(TERMINATED_STATUS)
