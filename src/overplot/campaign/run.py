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
from overplot.errors import OverplotError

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


class UnreadableOnWorkerError(OverplotError, FileNotFoundError):
    """A worker of an existing cluster cannot read a file the campaign needs."""


def needed_paths(campaign: Campaign, bank: Path) -> list[Path]:
    """What a worker reads of the campaign: the bank's index, each flight's data and map."""
    paths = [bank / "index.json"]
    for flight in campaign.flights:
        paths += [flight.path, *([] if flight.channel_map is None else [flight.channel_map])]
    return paths


def check_workers_read(client: Any, paths: list[Path]) -> None:
    """Every worker of ``client``'s cluster reads each of ``paths`` (the flights are read by
    the workers, at the client's paths): else the first worker's first missing one, named."""
    missing = client.run(first_unreadable, [str(p) for p in paths])
    names = {a: w.get("name", a) for a, w in client.scheduler_info()["workers"].items()}
    for address, path in sorted(missing.items()):
        if path is not None:
            raise UnreadableOnWorkerError(
                f"worker {names.get(address, address)} ({address}) cannot read {path}: on an "
                "existing cluster the campaign's files must be at the same paths on every "
                "worker (a shared file system)"
            )


def first_unreadable(paths: list[str]) -> str | None:
    """On a worker: the first of ``paths`` it cannot read (None: it reads them all)."""
    return next((p for p in paths if not os.access(p, os.R_OK)), None)


@contextlib.contextmanager
def campaign_client(
    campaign: Campaign, bank: Path, *, scheduler: str | None = None, workers: int | None = None
) -> Iterator[Any]:
    """A Dask client for ``campaign``'s flights: of a local cluster of ``workers`` processes
    (closed on leaving, on SIGTERM too), or of the existing cluster at ``scheduler``, whose
    every worker is first checked to read the campaign's files."""
    from dask.distributed import Client, LocalCluster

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
            if scheduler is not None:
                check_workers_read(client, needed_paths(campaign, bank))
            yield client
        finally:
            client.close()  # type: ignore[no-untyped-call]
            if cluster is not None:
                cluster.close(timeout=CLOSE_TIMEOUT_S)


def run_flights(
    client: Any,
    campaign: Campaign,
    bank: Path,
    *,
    identify: bool = False,
    live: bool = False,
    nonlinear: bool = True,
    on_done: Callable[[str], None] | None = None,
) -> tuple[list[dict[str, Any]], dict[str, FlightRun]]:
    """Every flight's rows, in the campaign's order, and by flight its run (how it ran), run
    on ``client``'s cluster (``campaign_client``; on the batch path unless ``live``;
    ``nonlinear``: with the nonlinear prediction); ``on_done`` is told each flight's name as
    it completes (in that order)."""
    from dask.distributed import as_completed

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
        # Released as soon as taken: a worker keeps a task's result while a client holds its
        # future, so holding them all kept every flight's rows in the workers' memory.
        name = futures.pop(future)
        done[name] = future.result()
        del future
        if on_done is not None:
            on_done(name)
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
