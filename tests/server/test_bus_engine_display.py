"""Issue 17 with the real processes: a real ``nats-server`` (JetStream in a temporary folder,
a free loopback port), one ``overplot engine`` fed by ``overplot sim`` over UDP, and
``overplot serve --bus`` display servers following its stream.

- (a) a bus-fed display shows the engine's frames: its ``/api/status`` counts them and its
  websocket sends the very bytes the engine published to the stream (read back here from
  JetStream by a client of our own), never re-encoded;
- (b) a display started late begins from the stream's history: its first message after the
  session is a ``history`` of frames from before it started, bytes as published;
- (c) the operator's initialize through a bus-fed display is done by the engine with the
  token and refused there without it;
- (d) the engine with the bus down says so in one line and exits non-zero; with nats-server
  killed mid-run it goes on recording every frame sent and counts what it could not publish.

Every process binds 127.0.0.1 on a free port, every wait is bounded, every process started
is stopped on the way out.
"""

from __future__ import annotations

import contextlib
import csv
import json
import re
import signal
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from websockets.sync.client import connect

from bus_helpers import (
    TESTPOINT,
    TOKEN,
    Viewer,
    frames_since_session,
    free_port,
    get,
    post,
    published,
    sim,
    start_display,
    start_engine,
    start_nats,
    status,
    stream_messages,
    until,
)
from overplot.bank.bank import ModelBank
from overplot.record import read_recording
from overplot_command import overplot


@pytest.fixture(scope="module")
def running(
    bank: ModelBank, stream: str, tmp_path_factory: pytest.TempPathFactory
) -> Iterator[dict[str, Any]]:
    """nats-server, the engine, one bus-fed display with a viewer, and the sim streaming."""
    folder = tmp_path_factory.mktemp("bus")
    with contextlib.ExitStack() as stack:
        url, server = start_nats(folder)
        stack.callback(server.stop)
        engine, port = start_engine(bank, url, folder, "--no-reports")  # its stop waits for none
        stack.callback(engine.stop)
        assert any(
            line.startswith(f"overplot engine: stream {stream} on ") for line in engine.lines
        )
        display, address = start_display(url, stream, folder / "display.stderr")
        stack.callback(display.stop)
        viewer = Viewer(stack.enter_context(connect(address.replace("http", "ws") + "ws")))
        stack.callback(viewer.close)
        flying = sim(port, folder / "sim.stderr")
        stack.callback(flying.stop)
        until(lambda: status(address)["telemetry"]["frames_accepted"] >= 120, timeout_s=60,
              say="the engine's frames reach the display")  # fmt: skip
        yield {"url": url, "display": address, "viewer": viewer, "folder": folder}


def test_a_bus_fed_display_sends_the_bytes_the_engine_published(
    running: dict[str, Any], stream: str
) -> None:
    viewer: Viewer = running["viewer"]
    until(lambda: len(viewer.of("frame")) >= 80, timeout_s=30, say="80 frames at the viewer")
    shown = viewer.of("frame")
    held = published(running["url"], stream)
    sent = [data for kind, data in held if kind in ("frames", "paired")]
    assert len(sent) >= len(shown)
    # the viewer's frames are the engine's, byte for byte, in the engine's order
    start = sent.index(shown[0])
    assert sent[start : start + len(shown)] == shown
    sessions = [data for kind, data in held if kind == "session"]
    assert viewer.of("session")[-1] in sessions
    bus = status(running["display"])["bus"]
    assert bus["connected"] and bus["stream"] == stream and bus["url"] == running["url"]
    assert bus["messages"] >= len(shown) and bus["missed"] == 0
    assert bus["lag_s"] is not None and 0 <= bus["lag_s"] < 5
    assert bus["engine"]["published"] > 0 and bus["engine"]["failed"] == 0


def test_b_a_display_started_late_starts_from_the_history(
    running: dict[str, Any], stream: str
) -> None:
    before = json.loads(running["viewer"].of("frame")[-1])["src"]
    folder: Path = running["folder"]
    late, address = start_display(running["url"], stream, folder / "late.stderr")
    try:
        with connect(address.replace("http", "ws") + "ws") as socket_:
            first = [socket_.recv(timeout=10) for _ in range(2)]
        assert [json.loads(m)["type"] for m in first] == ["session", "history"]
        history = first[1]
        assert isinstance(history, bytes)
        frames = json.loads(history)["frames"]
        assert len(frames) >= 80 and frames[0]["src"] <= before
        # the history's frames are the published ones since the session, joined, not re-encoded
        prefix, suffix = b'{"type":"history","frames":[', b"]}"
        assert history.startswith(prefix) and history.endswith(suffix)
        inner = history[len(prefix) : -len(suffix)]
        assert inner in b",".join(frames_since_session(published(running["url"], stream)))
    finally:
        late.stop()


def test_c_the_operators_initialize_goes_to_the_engine_and_needs_the_token(
    running: dict[str, Any],
) -> None:
    address = running["display"]
    code, body = post(address, "api/initialize")
    assert code == 403 and "needs the operator token (no operator token was given)" in body["error"]
    code, body = post(address, "api/initialize", token="not-the-token")
    assert code == 403 and "a wrong operator token" in body["error"]
    assert status(address)["initialized"] is False
    assert get(address, "api/operator", token=TOKEN) == (200, {"operator": True, "engineer": True})
    assert get(address, "api/operator", token="not-the-token") == (
        200,
        {"operator": False, "engineer": False},
    )
    code, body = post(address, "api/initialize", token=TOKEN)
    assert code == 200 and body["initialized"] is True, body
    until(lambda: status(address)["initialized"], timeout_s=5, say="the engine's status says so")
    assert status(address)["refused_actions"] == 2


def test_d_the_engine_with_the_bus_down_is_one_line(bank: ModelBank, tmp_path: Path) -> None:
    url = f"nats://127.0.0.1:{free_port()}"  # nothing listens there
    run = overplot("engine", "--bus", url, "--udp", "0", "--models", str(bank.folder),
                   "--testpoint", TESTPOINT, timeout_s=120)  # fmt: skip
    assert run.returncode == 1 and run.stdout == ""
    (line,) = run.stderr.strip().splitlines()
    assert line.startswith(f"overplot: cannot reach the bus at {url}: ")


def test_d_nats_killed_mid_run_the_engine_records_on_and_counts_the_loss(
    bank: ModelBank, tmp_path: Path, stream: str
) -> None:
    with contextlib.ExitStack() as stack:
        url, server = start_nats(tmp_path)
        stack.callback(server.stop)
        engine, port = start_engine(bank, url, tmp_path, "--record", str(tmp_path / "rec"))
        stack.callback(engine.stop)
        flying = sim(
            port, tmp_path / "sim.stderr", "--out", str(tmp_path / "sent.csv"), script="x29-fig7"
        )  # fmt: skip  (12 s: the shortest with a maneuver)
        stack.callback(flying.stop)
        until(lambda: stream_messages(url, stream) >= 40, timeout_s=30,
              say="the engine publishes")  # fmt: skip
        server.stop(how=signal.SIGKILL)
        engine.wait_line(r"^bus: lost nats://", timeout_s=10)
        assert flying.process.wait(60) == 0  # the rest of the flight, sent with the bus down
        time.sleep(1.0)  # the last datagrams reach the engine
        assert engine.process.poll() is None  # the engine runs on without its bus
        assert engine.stop() == 0
    (summary,) = [line for line in engine.lines if line.startswith("bus: published")]
    found = re.match(r"^bus: published (\d+) messages, (\d+) not published", summary)
    assert found and int(found[1]) > 0 and int(found[2]) > 0, summary
    with (tmp_path / "sent.csv").open() as sent_file:
        sent = [float(row["t"]) for row in csv.DictReader(sent_file)]
    (folder,) = [p for p in (tmp_path / "rec").iterdir() if p.is_dir()]
    recorded = read_recording(folder).frames["t"]
    assert len(sent) >= 12 * 40 and list(recorded) == pytest.approx(sent, abs=1e-6)
