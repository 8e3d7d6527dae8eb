"""``overplot campaign --scheduler`` on an existing Dask cluster: a ``dask scheduler`` and two
``dask worker`` processes on 127.0.0.1 (free ports, stopped in the teardown) give a table
identical to the local cluster's."""

import os
import signal
import socket
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from distributed import Client

from overplot_command import overplot

DASK = str(Path(sys.executable).with_name("dask"))


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


@pytest.fixture
def cluster(tmp_path: Path) -> Iterator[str]:
    """A scheduler and two one-thread workers on loopback: the scheduler's address."""
    address = f"tcp://127.0.0.1:{free_port()}"
    port = address.rsplit(":", 1)[1]
    commands = [
        [DASK, "scheduler", "--host", "127.0.0.1", "--port", port, "--no-dashboard"],
        *(
            [DASK, "worker", address, "--host", "127.0.0.1", "--nthreads", "1", "--no-dashboard",
             "--name", f"worker-{k}"]
            for k in range(2)
        ),
    ]  # fmt: skip
    processes: list[subprocess.Popen[bytes]] = []
    try:
        for k, command in enumerate(commands):
            with (tmp_path / f"dask-{k}.log").open("wb") as log:
                processes.append(subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT,
                                                  stdin=subprocess.DEVNULL, env=dict(os.environ)))  # fmt: skip
        with Client(address, timeout="60s") as client:
            client.wait_for_workers(2, timeout=120)
        yield address
    finally:
        for process in reversed(processes):
            process.send_signal(signal.SIGTERM)
        for process in processes:
            try:
                process.wait(15)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait(5)


def test_an_existing_cluster_gives_the_local_clusters_table(
    campaign_folder: Path, local_run: Path, cluster: str, tmp_path: Path
) -> None:
    out = tmp_path / "results"
    run = overplot("campaign", str(campaign_folder / "campaign.toml"), "--out", str(out),
                   "--scheduler", cluster, env={**os.environ, "XDG_CACHE_HOME": str(tmp_path)})  # fmt: skip
    assert run.returncode == 0, run.stderr
    assert "flight-500" not in run.stderr  # progress, not errors
    remote = pq.read_table(out / "campaign.parquet")
    local = pq.read_table(local_run / "campaign.parquet")
    assert remote.num_rows == local.num_rows > 0
    assert remote.equals(local)


def test_workers_with_a_scheduler_is_one_line(campaign_folder: Path, tmp_path: Path) -> None:
    run = overplot("campaign", str(campaign_folder / "campaign.toml"), "--out", str(tmp_path),
                   "--scheduler", "tcp://127.0.0.1:1", "--workers", "2")  # fmt: skip
    assert run.returncode == 1 and "--workers is for a local cluster" in run.stderr
    assert len(run.stderr.strip().splitlines()) == 1
