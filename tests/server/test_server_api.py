"""The display server over loopback: the status, the operator's controls and their checks, the
report folder's walls, bad websocket input, and a viewer that never reads."""

from __future__ import annotations

import http.client
import json
import logging
import socket
import threading
import time
from collections.abc import Callable, Iterator
from typing import Any
from urllib.parse import urlsplit

import numpy as np
import pytest
from websockets.sync.client import connect

from overplot.channels import Schema
from overplot.sim.flight import TELEMETRY_CHANNELS
from overplot.telemetry.frame import Frame

TESTPOINT = "DEMO-TP1-600FPS-H10K"


@pytest.fixture(scope="module")
def running(start_display: Callable[..., Any]) -> Iterator[Any]:
    with start_display() as server:
        (server.report_dir / "maneuver-001.pdf").write_bytes(b"%PDF-1.4 first maneuver")
        yield server


def ws_url(running: Any) -> str:
    return running.url.replace("http://", "ws://") + "ws"


def raw_get(running: Any, path: str) -> tuple[int, bytes]:
    """A GET sent exactly as written (no client-side normalizing of dots or escapes)."""
    parts = urlsplit(running.url)
    conn = http.client.HTTPConnection(parts.hostname, parts.port, timeout=5)
    conn.putrequest("GET", path, skip_accept_encoding=True)
    conn.endheaders()
    answer = conn.getresponse()
    body = answer.read()
    conn.close()
    return answer.status, body


# -- the status ---------------------------------------------------------------------------
def test_the_status_has_what_design_md_promises(running: Any, wait: Callable[..., None]) -> None:
    wait(
        lambda: running.status()["telemetry"]["frames_accepted"] > 80, what="two seconds of frames"
    )
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        for junk in (b"", b"\x00" * 7, b"OVPL garbage that is not a datagram"):
            sock.sendto(junk, running.udp)
    wait(lambda: running.status()["telemetry"]["rejected_total"] >= 3, what="the junk counted")
    status = running.status()
    telemetry = status["telemetry"]
    assert set(telemetry) >= {
        "frames_accepted",
        "rejected",
        "dropped",
        "frame_rate_hz",
        "data_age_s",
    }
    assert 36.0 < telemetry["frame_rate_hz"] < 44.0
    assert 0.0 <= telemetry["data_age_s"] < 0.5 and telemetry["stale"] is False
    assert telemetry["dropped_total"] == 0 and sum(telemetry["rejected"].values()) >= 3
    assert status["viewers"] == 0 and status["testpoint"] == TESTPOINT
    assert status["maneuver"] == {"number": 0, "state": "idle", "count": 0}
    assert telemetry["sources"][0]["name"] == "udp"


def test_the_page_and_its_files_are_served(running: Any) -> None:
    for path, kind in (
        ("/", "text/html"),
        ("/static/js/main.js", "javascript"),
        ("/static/vendor/uPlot.iife.min.js", "javascript"),
    ):
        parts = urlsplit(running.url)
        conn = http.client.HTTPConnection(parts.hostname, parts.port, timeout=5)
        conn.request("GET", path)
        answer = conn.getresponse()
        answer.read()
        assert answer.status == 200 and kind in answer.getheader("content-type", ""), path
        assert "default-src 'self'" in answer.getheader("content-security-policy", "")
        conn.close()
    code, points = running.get("/api/testpoints")
    assert code == 200 and TESTPOINT in [p["name"] for p in points["testpoints"]]


# -- the operator's controls --------------------------------------------------------------
@pytest.mark.parametrize(
    ("path", "payload", "token", "content_type", "status", "message"),
    [
        (
            "/api/initialize",
            {},
            None,
            "application/json",
            403,
            "initialize needs the operator token (no operator token",
        ),
        (
            "/api/initialize",
            {},
            "guess",
            "application/json",
            403,
            "initialize needs the operator token (a wrong operator token",
        ),
        ("/api/halt", {}, None, "application/json", 403, "halt needs the operator token"),
        (
            "/api/testpoint",
            {"name": TESTPOINT},
            None,
            "application/json",
            403,
            "select test point needs the operator token",
        ),
        (
            "/api/testpoint",
            {"name": "TP-NONE"},
            "TOKEN",
            "application/json",
            404,
            "no test point 'TP-NONE'",
        ),
        ("/api/testpoint", {}, "TOKEN", "application/json", 400, "the body needs 'name'"),
        (
            "/api/testpoint",
            {"name": 3},
            "TOKEN",
            "application/json",
            400,
            "'name' must be str, got 3",
        ),
        (
            "/api/testpoint",
            b"{not json",
            "TOKEN",
            "application/json",
            400,
            "body is not valid JSON",
        ),
        (
            "/api/testpoint",
            b'{"name": "x"}',
            "TOKEN",
            "text/plain",
            415,
            "expected Content-Type application/json",
        ),
        (
            "/api/initialize",
            {"window_s": 9.0},
            "TOKEN",
            "application/json",
            400,
            "window_s must be between 0 and 5.0 s",
        ),
        (
            "/api/initialize",
            {"when": "now"},
            "TOKEN",
            "application/json",
            400,
            "unknown field(s) ['when']",
        ),
        (
            "/api/initialize",
            b"[" * 2000 + b"]" * 2000,
            "TOKEN",
            "application/json",
            400,
            "body is nested too deeply",
        ),
        (
            "/api/initialize",
            b"[" * 5000,
            "TOKEN",
            "application/json",
            413,
            "body of 5000 bytes is over 4096",
        ),
    ],
)
def test_control_requests_are_checked(
    running: Any,
    path: str,
    payload: Any,
    token: str | None,
    content_type: str,
    status: int,
    message: str,
    caplog: pytest.LogCaptureFixture,
) -> None:
    caplog.set_level(logging.WARNING, logger="overplot.server.app")
    token = running.token if token == "TOKEN" else token
    code, body = running.post(path, payload, token=token, content_type=content_type)
    assert code == status and body["error"].startswith(message), body
    if status == 403:
        assert (
            "refused" in caplog.text
            and path.rsplit("/", 1)[1].replace("testpoint", "select test point") in caplog.text
        )
    assert running.status()["testpoint"] == TESTPOINT  # refused and nothing changed; still up


def test_the_operator_token_is_checked_by_the_page_s_question(running: Any) -> None:
    nobody = {"operator": False, "engineer": False}
    assert running.get("/api/operator")[1] == nobody
    assert running.get("/api/operator", token="nope")[1] == nobody
    # the operator is an engineer too (markers)
    everything = {"operator": True, "engineer": True}
    assert running.get("/api/operator", token=running.token)[1] == everything


def test_initialize_and_halt_as_the_operator(running: Any, wait: Callable[..., None]) -> None:
    reply = running.initialize_when_quiet()
    assert reply["initialized"] is True and 0.9 < reply["trim"]["nz_g"] < 1.1
    wait(lambda: running.status()["maneuver"]["state"] == "armed", what="armed")
    running.feeder.release()  # the doublets
    wait(
        lambda: running.status()["maneuver"]["state"] == "active", timeout_s=3.0, what="a maneuver"
    )
    code, body = running.post("/api/halt", {}, token=running.token)
    assert code == 200 and body == {"halted": 1}
    code, body = running.post(
        "/api/testpoint", {"name": "DEMO-TP2-500FPS-H05K"}, token=running.token
    )
    assert code == 200 and running.status()["testpoint"] == "DEMO-TP2-500FPS-H05K"
    code, body = running.post("/api/testpoint", {"name": TESTPOINT}, token=running.token)
    assert code == 200 and running.status()["initialized"] is False


# -- the report folder's walls ------------------------------------------------------------
@pytest.mark.parametrize(
    "path",
    [
        "/reports/../pyproject.toml",
        "/reports/..%2F..%2Fpyproject.toml",
        "/reports/%2e%2e%2f%2e%2e%2fetc%2fpasswd",
        "/reports/%2E%2E",
        "/reports//etc/passwd",
        "/reports/%2Fetc%2Fpasswd",
        "/reports/..\\..\\etc\\passwd",
        "/reports/maneuver-001.pdf%00.txt",
        "/static/../../pyproject.toml",
        "/static/%2e%2e/%2e%2e/%2e%2e/pyproject.toml",
        "/static/..%2f..%2fapp.py",
        "//etc/passwd",
    ],
)
def test_no_request_reads_outside_the_report_folder(running: Any, path: str) -> None:
    code, body = raw_get(running, path)
    assert code in (400, 404), (path, code)
    assert b"root:" not in body and b"[project]" not in body and b"import" not in body


def test_hard_copies_are_listed_and_served(running: Any, wait: Callable[..., None]) -> None:
    ending = f"Z-{TESTPOINT}-maneuver-001.pdf"  # <session start>-<test point>-maneuver-NNN

    def names() -> list[str]:
        return [r["name"] for r in running.get("/api/reports")[1]["reports"]]

    def halted() -> list[str]:  # written when the operator halted it (above)
        return [n for n in names() if n.endswith(ending)]

    wait(lambda: halted(), timeout_s=20, what="the halted maneuver's hard copy")
    (halted_name,) = halted()
    assert set(names()) >= {halted_name, "maneuver-001.pdf"}
    code, body = raw_get(running, f"/reports/{halted_name}")
    assert code == 200 and body.startswith(b"%PDF")
    code, body = raw_get(running, "/reports/maneuver-001.pdf")
    assert code == 200 and body == b"%PDF-1.4 first maneuver"


# -- viewers ------------------------------------------------------------------------------
def test_bad_websocket_messages_get_an_error_and_the_viewer_stays(running: Any) -> None:
    with connect(ws_url(running), open_timeout=5) as ws:
        for bad in ("not json", '{"type": "initialize"}', "[]", "x" * 5000):
            ws.send(bad)
        ws.send('{"type": "ping", "id": 42}')
        errors, pong = [], None
        deadline = time.monotonic() + 5
        while pong is None and time.monotonic() < deadline:
            message = json.loads(ws.recv(timeout=5))
            if message["type"] == "error":
                errors.append(message["message"])
            elif message["type"] == "pong":
                pong = message
        assert pong is not None and pong["id"] == 42
        assert len(errors) == 4 and errors[0].startswith("message is not valid JSON")
    assert running.status()["bad_messages"] >= 4


def test_a_viewer_that_never_reads_holds_up_nobody(running: Any, wait: Callable[..., None]) -> None:
    """One viewer stops reading (a tiny receive buffer, never emptied); the server keeps at
    most a few frames for it, drops the rest, and another viewer sees every new frame."""
    parts = urlsplit(running.url)
    stalled_sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    stalled_sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 2048)
    stalled_sock.connect((parts.hostname, parts.port))
    seen: list[float] = []
    stop = threading.Event()

    def read(ws: Any) -> None:
        while not stop.is_set():
            try:
                message = json.loads(ws.recv(timeout=0.5))
            except TimeoutError:
                continue
            if message["type"] == "frame":
                seen.append(message["t"])

    # max_queue=1: the client library itself stops reading the socket once it holds a message
    with (
        connect(ws_url(running), sock=stalled_sock, max_queue=1, close_timeout=0.5) as stalled,
        connect(ws_url(running), open_timeout=5) as reader,
    ):
        thread = threading.Thread(target=read, args=(reader,), daemon=True)
        thread.start()
        try:
            wait(lambda: running.status()["viewers"] == 2, what="two viewers")
            running.feeder.pause()
            time.sleep(0.1)
            # A burst at 1 kHz, 25 times the live rate, straight into the pool.
            schema = Schema.of(TELEMETRY_CHANNELS)
            values = np.ones(len(schema.names))
            t0 = running.feeder.t_s + 1.0
            burst = [round(t0 + 0.025 * k, 6) for k in range(3000)]
            for t in burst:
                running.pool.publish(Frame(t, schema, values.copy()))
                time.sleep(0.001)
            wait(
                lambda: seen and seen[-1] == burst[-1],
                timeout_s=5,
                what="the reader has the last frame",
            )
            queues = {q["peer"]: q for q in running.status()["viewer_queues"]}
            stalled_peer = "{}:{}".format(*stalled_sock.getsockname()[:2])
            assert queues[stalled_peer]["dropped"] > 0 and queues[stalled_peer]["queued"] <= 8
            assert len(set(seen) & set(burst)) > 0.95 * len(burst)  # the reader lost almost nothing
            del stalled
        finally:
            stop.set()
            thread.join(2)
            running.feeder.resume()
    wait(lambda: running.status()["viewers"] == 0, what="both viewers gone")
