"""``overplot campaign --scheduler`` on a cluster whose worker cannot read the campaign's files
stops before submitting, with one line naming the worker and the first file it lacks. The
worker is a real ``dask worker`` in a mount namespace of its own, where a tmpfs hides the
campaign's folder: the same paths, another file system, as on another machine."""

from __future__ import annotations

import shutil
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
from distributed import Client

from overplot_command import overplot
from processes import Process, free_port

DASK = str(Path(sys.executable).with_name("dask"))
WORKER = "elsewhere"


@pytest.fixture
def blind_cluster(campaign_folder: Path, tmp_path: Path) -> Iterator[str]:
    """A scheduler and one worker that does not see ``campaign_folder``: the address."""
    port = str(free_port())
    address = f"tcp://127.0.0.1:{port}"
    scheduler = Process(["scheduler", "--host", "127.0.0.1", "--port", port,
                         "--no-dashboard"], tmp_path / "scheduler.log", command=[DASK])  # fmt: skip
    # unshare -r: a user namespace too, so that the mount needs no privilege of the caller
    hide = f"mount -t tmpfs none {campaign_folder} && exec {DASK} worker {address} " \
           f"--host 127.0.0.1 --nthreads 1 --no-dashboard --name {WORKER}"  # fmt: skip
    worker = Process(["-rm", "sh", "-c", hide], tmp_path / "worker.log", command=["unshare"])
    try:
        with Client(address, timeout="60s") as client:
            client.wait_for_workers(1, timeout=60)
        yield address
    finally:
        worker.stop()
        scheduler.stop()


def test_a_worker_that_cannot_read_a_flight_is_named(
    campaign_folder: Path, blind_cluster: str, tmp_path: Path
) -> None:
    # The campaign's own, but with the bank built once, copied where the worker sees it.
    shutil.copytree(campaign_folder / "bank", tmp_path / "bank")
    text = (campaign_folder / "campaign.toml").read_text()
    plan = tmp_path / "campaign.toml"
    plan.write_text(text.replace('cards = "cards.toml"', f'models = "{tmp_path / "bank"}"')
                    .replace('file = "flights/', f'file = "{campaign_folder}/flights/'))  # fmt: skip
    run = overplot("campaign", str(plan), "--out", str(tmp_path / "out"),
                   "--scheduler", blind_cluster)  # fmt: skip
    assert run.returncode == 1, run.stderr
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1, run.stderr
    first = campaign_folder / "flights" / "tp500.parquet"  # the bank is seen: the first flight
    assert f"worker {WORKER} (" in lines[0] and f"cannot read {first}:" in lines[0]
    assert "same paths on every worker" in lines[0]
