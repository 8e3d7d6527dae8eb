"""The campaign at scale (issue 18 point 6): N simulated flights of M minutes through the real
``overplot campaign`` (a subprocess), with one and with two local Dask workers.

The flights: the demo campaign's ten test points (``sim.campaign``), several sorties each,
every sortie flown from its own trim with its own seed (``fly_campaign(sorties=...)``) and
its 38 s of maneuvers (the paper's fig6 and fig7, 4 s of quiet at the end) repeated end to end
to M minutes (``sortie_s``), as a sortie repeats its maneuvers at a test point; the campaign
file lists the first N, the test points in turn. Flying them is cheap (the simulator flies 38
s a flight; the rest is writing Parquet): about 3.5 s a 30-minute flight on this machine, so
100 take some 6 minutes; ``--flights-dir`` keeps them (with a note of what was asked) so that
a second run, and both worker counts, share them. The model bank is built once before the
runs (``campaign.run.model_bank``, cached) so that neither run pays for it.

Memory: the peak resident set (``VmHWM`` of /proc/PID/status) of each Dask worker process
(the LocalCluster's spawned children of the ``overplot campaign`` process), polled every
0.2 s while the run lasts; the table gives the largest over the workers. One flight in
memory per worker (``campaign.run``: one task a flight, one thread a worker) bounds it: it
does not grow with the number of flights.

Run: ``python bench/bench_campaign_scale.py [--flights 100] [--minutes 30] [--workers 1 2]
[--flights-dir DIR] [--no-nonlinear]``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import psutil

from overplot.campaign.plan import load_campaign
from overplot.campaign.run import model_bank
from overplot.sim.campaign import CAMPAIGN_FILE, campaign_points, campaign_text, fly_campaign
from table import header, row

NOTE = "scale.json"
POLL_S = 0.2


def flights(folder: Path, n: int, minutes: float) -> tuple[Path, float]:
    """The campaign file over ``n`` flights of ``minutes`` in ``folder`` (flown unless the
    folder's note says they are there already), and how long flying took, s (0: reused)."""
    asked = {"flights": n, "minutes": minutes}
    note = folder / NOTE
    if note.exists() and json.loads(note.read_text()) == asked:
        return folder / CAMPAIGN_FILE, 0.0
    points = campaign_points()
    start = time.perf_counter()
    done = fly_campaign(
        folder, points=points, sorties=math.ceil(n / len(points)), sortie_s=minutes * 60.0
    )
    fly_s = time.perf_counter() - start
    by_sortie = sorted(done.flights, key=lambda name: (name.rsplit("-S", 1)[-1], name))[:n]
    (folder / CAMPAIGN_FILE).write_text(
        campaign_text(
            [(done.testpoints[name], done.flights[name]) for name in by_sortie],
            folder,
            [p.name for p in done.next_points],
        ),
        encoding="utf-8",
    )
    note.write_text(json.dumps(asked))
    return folder / CAMPAIGN_FILE, fly_s


def _hwm_kib(proc: psutil.Process) -> int | None:
    try:
        with open(f"/proc/{proc.pid}/status", encoding="ascii") as status:
            for line in status:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def _is_worker(proc: psutil.Process) -> bool:
    try:
        cmdline = " ".join(proc.cmdline())
    except psutil.Error:
        return False
    return "spawn_main" in cmdline or "forkserver" in cmdline


def run_campaign(campaign: Path, out: Path, workers: int, nonlinear: bool) -> dict[str, float]:
    """``overplot campaign`` with ``workers`` local workers: wall time, s, the largest peak
    resident set of a worker, MiB, the workers seen and the rows written."""
    command = [sys.executable, "-m", "overplot.cli", "campaign", str(campaign), "--out",
               str(out), "--workers", str(workers), "--json"]  # fmt: skip
    if not nonlinear:
        command.append("--no-nonlinear")
    peak: dict[int, int] = {}
    start = time.perf_counter()
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    parent = psutil.Process(proc.pid)
    while proc.poll() is None:
        try:
            children = parent.children(recursive=True)
        except psutil.Error:
            children = []
        for child in children:
            if _is_worker(child) and (hwm := _hwm_kib(child)) is not None:
                peak[child.pid] = max(peak.get(child.pid, 0), hwm)
        time.sleep(POLL_S)
    wall_s = time.perf_counter() - start
    stdout = proc.stdout.read() if proc.stdout else ""
    if proc.returncode != 0:
        raise SystemExit(f"overplot campaign failed ({proc.returncode})")
    summary = json.loads(stdout)
    return {
        "wall_s": wall_s,
        "peak_mib": max(peak.values(), default=0) / 1024,
        "workers_seen": len(peak),
        "rows": summary["rows"],
        "maneuvers": summary["maneuvers"],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--flights", type=int, default=100)
    parser.add_argument("--minutes", type=float, default=30.0)
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--flights-dir", type=Path, default=None)
    parser.add_argument("--no-nonlinear", dest="nonlinear", action="store_false")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch:
        folder = args.flights_dir or Path(scratch) / "flights"
        folder.mkdir(parents=True, exist_ok=True)
        campaign, fly_s = flights(folder, args.flights, args.minutes)
        hours = args.flights * args.minutes / 60.0
        start = time.perf_counter()
        model_bank(load_campaign(campaign))  # built and cached once, before the runs
        bank_s = time.perf_counter() - start
        header(
            "",
            f"{args.flights} flights of {args.minutes:g} min ({hours:g} flight hours at 40 Hz), "
            f"{'with' if args.nonlinear else 'without'} the nonlinear prediction; "
            f"{os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}; {time.strftime('%Y-%m-%d')}"
            f"; flying {fly_s:.0f} s (0: reused), the bank {bank_s:.0f} s",
        )
        counts = set()
        for workers in args.workers:
            got = run_campaign(campaign, Path(scratch) / f"out-{workers}", workers,
                               args.nonlinear)  # fmt: skip
            counts.add((got["rows"], got["maneuvers"]))
            row(f"{workers} worker(s): wall time, s", got["wall_s"], digits=1)
            row(f"{workers} worker(s): flight hours per wall second", hours / got["wall_s"],
                digits=3)  # fmt: skip
            row(f"{workers} worker(s): x real time", hours * 3600.0 / got["wall_s"], digits=0)
            row(f"{workers} worker(s): peak RSS of a worker (VmHWM, {got['workers_seen']:g} "
                "seen), MiB", got["peak_mib"], digits=0)  # fmt: skip
        print(f"rows, maneuvers: {sorted(counts)} (one entry: the runs agree)")


if __name__ == "__main__":
    main()
