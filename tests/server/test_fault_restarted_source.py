"""Issue 14, item 1, with the real processes: ``overplot serve`` receiving overplot datagrams,
``overplot sim`` streaming into it, the operator initializing through the API; then the sender
stops and a second ``overplot sim`` run streams into the same port, its time from zero again.

Before the fix the engine refused every frame of the second run (``engine_out_of_order``
climbing) while the status said 40 Hz and not stale, viewers got nothing, and initialize
"succeeded" on the dead run's last data. Now:

- initialize after the first run stopped, before the second stream's frames, is refused
  (409, "no live flight data"): it does not wait, and never takes the dead run's trim;
- the second run is a new stream: ``telemetry.new_streams`` is 1, ``telemetry.stream`` says
  where the time went back, the session is not initialized (a ``session`` message tells the
  viewers), the status is not stale and its rate is the second run's 40 Hz;
- the viewer (a websocket client here) gets the new stream's frames at once, absolute, and
  paired frames with predictions after one initialize;
- the recording holds the ``new_stream`` entry.

Every process binds 127.0.0.1 on a port of the system's choice, every wait is bounded, and
every process started is stopped on the way out.
"""

from __future__ import annotations

import contextlib
import json
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import ClientConnection, connect

from overplot.bank.bank import ModelBank
from overplot.record import NewStreamEntry, read_recording
from processes import Process, post, until
from processes import serve as start_serve
from processes import status as _status

TESTPOINT = "DEMO-TP1-600FPS-H10K"
TOKEN = "fault-restarted-source-token"


class Viewer:
    """A websocket viewer that keeps every message it is sent (a thread reads them)."""

    def __init__(self, socket: ClientConnection) -> None:
        self._socket = socket
        self.messages: list[dict[str, Any]] = []
        self._lock = threading.Lock()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        with contextlib.suppress(ConnectionClosed):  # the connection closing ends the reader
            for data in self._socket:
                with self._lock:
                    self.messages.append(json.loads(data))

    def taken(self) -> int:
        with self._lock:
            return len(self.messages)

    def since(self, start: int, kind: str) -> list[dict[str, Any]]:
        with self._lock:
            return [m for m in self.messages[start:] if m["type"] == kind]

    def close(self) -> None:
        self._socket.close()
        self._reader.join(5)


@pytest.fixture(params=["udp", "ch10-udp"])
def link(request: pytest.FixtureRequest) -> str:
    """The telemetry link: overplot datagrams, or Chapter 10 over UDP."""
    return str(request.param)


@pytest.fixture
def served(bank: ModelBank, tmp_path: Path, link: str) -> Iterator[tuple[str, int, Process, Path]]:
    """``overplot serve`` on free ports, recording; (its URL, its UDP port, it, the folder)."""
    record = tmp_path / "recordings"
    serve, url, port = start_serve(
        ["--models", str(bank.folder), f"--{link}", "0", "--port", "0", "--token", TOKEN,
         "--testpoint", TESTPOINT, "--reports", str(tmp_path / "reports"),
         "--record", str(record)],
        tmp_path / "serve.stderr", receiver=link,
    )  # fmt: skip
    try:
        yield url, port, serve, record
    finally:
        serve.stop()


def _initialize(url: str) -> tuple[int, dict[str, Any]]:
    return post(url, "api/initialize", TOKEN)


def _sim(link: str, port: int, log: Path, seed: int) -> Process:
    # paced in real time (the status's rate is measured against it), stopped by the test in
    # the quiet start, before the first doublet at 5 s
    return Process(
        ["sim", "--script", "x29-fig6", "--seed", str(seed), f"--{link}", f"127.0.0.1:{port}"],
        log,
    )


def test_a_restarted_sim_is_a_new_stream_that_one_initialize_recovers(
    served: tuple[str, int, Process, Path], tmp_path: Path, link: str
) -> None:
    url, port, serve, record = served
    with contextlib.ExitStack() as stack:
        viewer = Viewer(stack.enter_context(connect(url.replace("http", "ws") + "ws")))
        stack.callback(viewer.close)
        first = _sim(link, port, tmp_path / "sim1.stderr", seed=1)
        stack.callback(first.stop)
        until(lambda: _status(url)["telemetry"]["frames_accepted"] >= 60, timeout_s=30,
              say="the first run's frames reach the engine")  # fmt: skip
        code, answer = _initialize(url)
        assert code == 200, answer
        until(lambda: _status(url)["engine"]["paired"] >= 40, timeout_s=10, say="paired frames")
        first.stop()
        # The sender is gone: its last data is no trim. Refused at once (no waiting).
        until(lambda: _status(url)["telemetry"]["stale"], timeout_s=5, say="stale")
        time.sleep(1.2)  # longer than the session's lost_after_s
        code, answer = _initialize(url)
        assert code == 409 and "no live flight data" in answer["error"], answer

        mark = viewer.taken()
        second = _sim(link, port, tmp_path / "sim2.stderr", seed=2)
        stack.callback(second.stop)
        until(lambda: _status(url)["telemetry"]["new_streams"] == 1, timeout_s=30,
              say="the second run is a new stream")  # fmt: skip
        time.sleep(2.5)  # the rate's window (2 s) holds only the new stream's frames
        status = _status(url)
        telemetry = status["telemetry"]
        assert telemetry["new_streams"] == 1 and not telemetry["stale"], telemetry
        assert 35.0 <= telemetry["frame_rate_hz"] <= 45.0, telemetry
        stream = telemetry["stream"]
        assert stream["t_start_s"] < 1.0 < stream["previous_t_end_s"], stream
        assert status["initialized"] is False and status["maneuver"]["state"] == "idle"
        # what the engine refused: the few frames that confirmed the new stream, no more
        assert telemetry["rejected"].get("engine_out_of_order", 0) <= 3, telemetry
        sessions = viewer.since(mark, "session")
        assert sessions and sessions[-1]["initialized"] is False
        raw = until(lambda: viewer.since(mark, "frame"), timeout_s=5, say="raw frames")
        assert not any(f["init"] for f in raw) and min(f["src"] for f in raw) < 2.0

        code, answer = _initialize(url)  # one initialize, on the new stream
        assert code == 200, answer
        mark = viewer.taken()
        paired = until(
            lambda: [f for f in viewer.since(mark, "frame") if f["init"] and f["pred"]],
            timeout_s=5, say="paired frames after the new initialize",
        )  # fmt: skip
        t_init = _status(url)["t_init"]  # on the new stream's time, its ticks from there
        assert stream["t_start_s"] < t_init < stream["t_start_s"] + 10.0
        assert all(f["t"] >= t_init - 1e-9 for f in paired)
        second.stop()
    serve.stop()  # Ctrl-C, as a user stops it: the recording is closed
    (log,) = record.rglob("log.jsonl")
    (entry,) = read_recording(log.parent).entries(NewStreamEntry)
    assert entry.t == stream["t_start_s"] and entry.previous_t == stream["previous_t_end_s"]
