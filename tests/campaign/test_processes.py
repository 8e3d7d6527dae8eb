"""A stopped ``overplot campaign`` leaves no Dask worker behind: a real run over the small
campaign's flights (flown again and again, so that it is still running), its local cluster's
worker processes found under it in /proc, and the run stopped by SIGTERM (it closes its
cluster and exits 128 + 15, as a shell reports a process SIGTERM ended) or killed by SIGKILL
(the workers end with it): no worker left within seconds."""

from __future__ import annotations

import contextlib
import os
import signal
from pathlib import Path

import pytest

from processes import Process, alive, children, until

FLIGHTS = 40  # far more than the run lasts before the signal
WORKERS = 2
GONE_S = 10.0  # the cluster's close is bounded by 10 s (campaign.run.CLOSE_TIMEOUT_S)


def _campaign(folder: Path, out: Path) -> Path:
    """The small campaign's two flights, each listed ``FLIGHTS // 2`` times."""
    flights = "".join(
        f'[[flight]]\nname = "f{k}"\nfile = "{folder / "flights" / f"tp{tp}.parquet"}"\n'
        f'testpoint = "TP-{tp}"\n\n'
        for k in range(FLIGHTS)
        for tp in (500 + 100 * (k % 2),)
    )
    path = out / "long.toml"
    path.write_text(
        f'[campaign]\nname = "long"\ncards = "{folder / "cards.toml"}"\n\n{flights}'
        '[[next]]\ntestpoint = "TP-700"\n'
    )
    return path


def _workers(pid: int) -> list[int]:
    """The spawned processes under ``pid`` (the workers, multiprocessing's resource tracker)."""
    return [
        c for c in children(pid) if b"multiprocessing" in Path(f"/proc/{c}/cmdline").read_bytes()
    ]


@pytest.mark.parametrize("how", [signal.SIGTERM, signal.SIGKILL], ids=["sigterm", "sigkill"])
def test_a_stopped_campaign_leaves_no_worker(
    campaign_folder: Path, tmp_path: Path, how: signal.Signals
) -> None:
    plan = _campaign(campaign_folder, tmp_path)
    env = {"XDG_CACHE_HOME": str(tmp_path / "cache")}
    run = Process(["campaign", str(plan), "--out", str(tmp_path / "out"), "--workers",
                   str(WORKERS)], tmp_path / "campaign.log", env=env)  # fmt: skip
    workers: list[int] = []
    try:
        workers += until(lambda: (w := _workers(run.process.pid)) and len(w) > WORKERS and w,
                         timeout_s=60, say="the local cluster's workers started")  # fmt: skip
        run.process.send_signal(how)
        code = run.process.wait(GONE_S + 5)
        until(lambda: not any(map(alive, workers)), timeout_s=GONE_S, say="the workers ended")
        if how == signal.SIGTERM:  # it closed its cluster and exited by itself
            assert code == 128 + signal.SIGTERM, run.stderr()
    finally:
        run.stop()
        for pid in filter(alive, workers):  # a worker that outlived it: not left running
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)
