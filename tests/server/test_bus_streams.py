"""Issue 17 point 3 with the real processes: two ``overplot engine`` on two streams (``alpha``
and ``bravo``, each fed by its own ``overplot sim`` at its own test point's condition), and
display servers that show both: ``serve --bus URL --stream alpha --stream bravo``, and
``serve --bus URL`` (every stream) started before either engine.

- every stream is found, at start and as it appears; ``GET /api/streams`` lists them with
  their test point and whether their engine is live;
- a websocket viewer of ``/ws?stream=NAME`` is sent that stream's frames only, the bytes its
  engine published (read back here from JetStream), and ``/ws`` the first stream's;
- ``/api/status?stream=NAME`` is that stream's, an operator's action with ``?stream=NAME``
  is done by that stream's engine (and refused there without the token);
- an engine stopped: its stream is listed as not live, the other's still live.
"""

from __future__ import annotations

import contextlib
import json
from collections.abc import Iterator
from typing import Any

import pytest
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

from bus_helpers import (
    STREAMS,
    TESTPOINT,
    TOKEN,
    Viewer,
    get,
    post,
    published,
    stream_status,
    two_streams,
    until,
)
from overplot.bank.bank import ModelBank
from overplot_command import overplot

FRAMES = 40  # a second of frames at each viewer


@pytest.fixture(scope="module")
def running(bank: ModelBank, tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, Any]]:
    with two_streams(bank, tmp_path_factory.mktemp("streams")) as running:
        yield running


def frames_of(url: str, stream: str) -> list[bytes]:
    return [data for kind, data in published(url, stream) if kind in ("frames", "paired")]


def test_every_stream_is_found_and_listed_with_its_test_point(
    running: dict[str, Any], bank: ModelBank
) -> None:
    # before any engine: no stream, and nothing to show yet
    assert running["early"]["streams"] == (200, {"streams": [], "default": None})
    code, body = running["early"]["status"]
    assert code == 503 and body == {"error": "no stream on the bus yet"}
    lines = running["every_process"].lines
    assert {"bus: stream alpha found", "bus: stream bravo found"} <= set(lines)
    aircraft = {e["testpoint"]: e["aircraft"] for e in bank.entries}  # the bank's own
    listed = [{"stream": name, "testpoint": tp, "aircraft": aircraft[tp], "live": True}
              for name, tp in STREAMS.items()]  # fmt: skip
    assert all(listed_["aircraft"] for listed_ in listed)
    for address in (running["every"], running["two"]):
        assert get(address, "api/streams") == (200, {"streams": listed, "default": "alpha"})


@pytest.mark.parametrize("display", ["every", "two"])
def test_each_viewer_is_sent_its_own_streams_frames_as_published(
    running: dict[str, Any], display: str
) -> None:
    ws = running[display].replace("http", "ws") + "ws"
    with contextlib.ExitStack() as stack:
        viewers = {name: Viewer(stack.enter_context(connect(f"{ws}?stream={name}")))
                   for name in STREAMS}  # fmt: skip
        viewers["default"] = Viewer(stack.enter_context(connect(ws)))
        for viewer in viewers.values():
            stack.callback(viewer.close)
        for viewer in viewers.values():
            until(lambda v=viewer: len(v.of("frame")) >= FRAMES, timeout_s=30,
                  say=f"{FRAMES} frames at each viewer")  # fmt: skip
        shown_by = {name: viewer.of("frame") for name, viewer in viewers.items()}
        sent = {name: frames_of(running["url"], name) for name in STREAMS}  # read after
        for name, viewer in viewers.items():
            own = "alpha" if name == "default" else name
            other = "bravo" if own == "alpha" else "alpha"
            shown = shown_by[name]
            start = sent[own].index(shown[0])  # the engine's bytes, in the engine's order
            assert sent[own][start : start + len(shown)] == shown
            assert not set(shown) & set(sent[other])
            (session,) = {json.loads(m)["testpoint"] for m in viewer.of("session")}
            assert session == STREAMS[own]


def test_status_and_the_operators_actions_go_to_the_chosen_stream(
    running: dict[str, Any],
) -> None:
    address = running["two"]
    for name, testpoint in STREAMS.items():
        status = stream_status(address, name)
        assert status["bus"]["stream"] == name and status["testpoint"] == testpoint
    default = get(address, "api/status")[1]
    assert default["bus"]["stream"] == "alpha" and default["testpoint"] == TESTPOINT
    code, body = get(address, "api/status?stream=nope")
    assert code == 404 and body["error"] == "no stream 'nope' here (streams: alpha, bravo)"
    with connect(address.replace("http", "ws") + "ws?stream=nope") as socket_:
        assert json.loads(socket_.recv(timeout=10)) == {
            "type": "error", "message": "no stream 'nope' here (streams: alpha, bravo)"
        }  # fmt: skip
        with pytest.raises(ConnectionClosed):
            socket_.recv(timeout=10)
    code, body = post(address, "api/initialize?stream=bravo")
    assert code == 403 and "needs the operator token" in body["error"]
    assert get(address, "api/operator?stream=bravo", token=TOKEN) == (
        200,
        {"operator": True, "engineer": True},
    )
    code, body = post(address, "api/initialize?stream=bravo", token=TOKEN)
    assert code == 200 and body["initialized"] is True, body
    until(lambda: stream_status(address, "bravo")["initialized"], timeout_s=5,
          say="bravo's engine says it is initialized")  # fmt: skip
    assert stream_status(address, "alpha")["initialized"] is False
    assert stream_status(address, "bravo")["refused_actions"] == 1
    assert stream_status(address, "alpha")["refused_actions"] == 0
    assert stream_status(running["every"], "bravo")["initialized"] is True  # the engine's own


def test_a_stopped_engine_is_listed_as_not_live(running: dict[str, Any]) -> None:
    running["engines"]["bravo"].stop()
    for address in (running["every"], running["two"]):

        def live(address: str = address) -> dict[str, bool]:
            return {e["stream"]: e["live"] for e in get(address, "api/streams")[1]["streams"]}

        until(lambda: live() == {"alpha": True, "bravo": False}, timeout_s=10,
              say="bravo not live, alpha live")  # fmt: skip


def test_a_stream_name_that_cannot_be_a_subject_is_one_line() -> None:
    run = overplot("serve", "--bus", "nats://127.0.0.1:1", "--stream", "alpha", "--stream",
                   "no.dots", timeout_s=60)  # fmt: skip
    assert run.returncode == 1 and run.stdout == ""
    assert run.stderr.splitlines() == [
        "overplot: stream name 'no.dots': use letters, digits, '_' and '-' (at most 64)"
    ]
