"""Issue 17's faults, with the real processes (a real ``nats-server``, ``overplot engine`` fed by
``overplot sim`` over UDP, ``overplot serve --bus`` display servers, and the page in Debian's
chromium where the page is what is checked):

- a display server killed and restarted: the engine and the other display server go on as if
  nothing happened; the restarted one fills its windows from the stream's history, frames from
  before its restart, as the other display showed them;
- nats-server killed and restarted (same port, same store): the engine records every frame
  the simulator sent and publishes what it held for the bus once it is back, so the display's
  history holds every frame; the page says "BUS LOST" while the bus is down and resumes by
  itself; the outage is marked: ``bus.last_gap_s`` in ``/api/status``, "bus gap N s" on the
  page;
- the engine killed: the data age grows (the status's ``bus.lag_s`` and the page's), the page
  says STALE; an engine started again on the stream begins a new epoch at the displays and
  its frames flow;
- ``/api/status``'s ``bus`` block, in each: connected, lag, missed, losses, the outage.

Every process binds 127.0.0.1 on a free port, every wait is bounded, every process started
is stopped on the way out (an ``ExitStack`` per test).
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

import pytest
from playwright.sync_api import Browser, Page
from websockets.sync.client import connect

from bus_helpers import (
    Process,
    Viewer,
    sim,
    start_display,
    start_engine,
    start_nats,
    status,
    until,
)
from overplot.bank.bank import ModelBank
from overplot.record import read_recording

PAGE_WAIT_MS = 10_000
LIVE_S = 2.0  # a live stream's lag at most, on a loaded machine (40 Hz: 25 ms when idle)


@pytest.fixture
def stack() -> Iterator[contextlib.ExitStack]:
    with contextlib.ExitStack() as processes:
        yield processes


def started(stack: contextlib.ExitStack, process: Process) -> Process:
    stack.callback(process.stop)
    return process


def viewer(stack: contextlib.ExitStack, address: str) -> Viewer:
    watching = Viewer(stack.enter_context(connect(address.replace("http", "ws") + "ws")))
    stack.callback(watching.close)
    return watching


def page_on(stack: contextlib.ExitStack, browser: Browser, address: str) -> Page:
    page = browser.new_page()
    stack.callback(page.close)
    page.goto(address + "?probe")  # js/bench_probe.js: the page's store on window.overplot
    return page


def frames_at(address: str) -> int:
    return int(status(address)["telemetry"]["frames_accepted"])


def src_of(frame: bytes) -> float:
    return float(json.loads(frame)["src"])


def test_a_display_server_restarted_backfills_and_nobody_else_notices(
    bank: ModelBank, stream: str, tmp_path: Path, stack: contextlib.ExitStack
) -> None:
    url, server = start_nats(tmp_path)
    started(stack, server)
    engine, port = start_engine(bank, url, tmp_path)
    started(stack, engine)
    display_a, address_a = start_display(url, stream, tmp_path / "a.stderr")
    started(stack, display_a)
    display_b, address_b = start_display(url, stream, tmp_path / "b.stderr")
    started(stack, display_b)
    watching_a = viewer(stack, address_a)
    started(stack, sim(port, tmp_path / "sim.stderr"))
    until(lambda: frames_at(address_b) >= 80, timeout_s=30, say="frames at display b")
    display_b.stop(how=signal.SIGKILL)
    killed_after = src_of(watching_a.of("frame")[-1])
    shown_a = len(watching_a.of("frame"))
    # the other display and the engine go on: more frames, the bus never lost, nothing failed
    until(lambda: len(watching_a.of("frame")) >= shown_a + 60, timeout_s=10,
          say="display a's viewer gets frames on")  # fmt: skip
    bus = status(address_a)["bus"]
    assert bus["connected"] and bus["losses"] == 0 and bus["missed"] == 0
    assert bus["down_s"] is None and bus["last_gap_s"] is None
    assert bus["lag_s"] is not None and 0 <= bus["lag_s"] < LIVE_S and bus["engine_age_s"] < LIVE_S
    assert bus["engine"]["connected"] and bus["engine"]["failed"] == 0
    assert engine.process.poll() is None
    assert not [line for line in engine.lines if line.startswith("bus:")]
    # display b again: its first viewer starts from the stream's history, which reaches back
    # before its restart, frame for frame what display a showed then
    display_b, address_b = start_display(url, stream, tmp_path / "b-again.stderr")
    started(stack, display_b)
    with connect(address_b.replace("http", "ws") + "ws") as socket_:
        first = [socket_.recv(timeout=10) for _ in range(2)]
    assert [json.loads(m)["type"] for m in first] == ["session", "history"]
    history = json.loads(first[1])["frames"]
    before = [f for f in history if f["src"] <= killed_after]
    assert len(before) >= 80
    shown = {src_of(m): json.loads(m) for m in watching_a.of("frame")}
    assert all(shown[f["src"]] == f for f in before if f["src"] in shown)
    assert sum(f["src"] in shown for f in before) >= 80
    assert status(address_b)["bus"]["missed"] == 0


def test_b_nats_restarted_the_page_says_bus_lost_resumes_and_marks_the_gap(
    bank: ModelBank, stream: str, tmp_path: Path, stack: contextlib.ExitStack, browser: Browser
) -> None:
    url, server = start_nats(tmp_path)
    started(stack, server)
    port = int(url.rsplit(":", 1)[1])
    engine, udp = start_engine(bank, url, tmp_path, "--record", str(tmp_path / "rec"))
    started(stack, engine)
    display, address = start_display(url, stream, tmp_path / "display.stderr")
    started(stack, display)
    page = page_on(stack, browser, address)
    flying = started(
        stack,
        sim(
            udp,
            tmp_path / "sim.stderr",
            "--out",
            str(tmp_path / "sent.csv"),
            "--script",
            "pitch-3211",
        ),
    )
    until(lambda: frames_at(address) >= 80, timeout_s=30, say="frames at the display")
    page.wait_for_function("() => overplot.store.t.length >= 40", timeout=PAGE_WAIT_MS)
    assert page.locator("#st-bus").inner_text().startswith("connected")
    assert page.locator("#st-bus-lost").is_hidden()

    server.stop(how=signal.SIGKILL)
    killed_at = time.time()
    page.locator("#st-bus-lost").wait_for(state="visible", timeout=PAGE_WAIT_MS)
    assert re.match(r"^down \d+\.\d s", page.locator("#st-bus").inner_text())
    page.locator("#st-stale").wait_for(state="visible", timeout=PAGE_WAIT_MS)
    bus = status(address)["bus"]
    assert not bus["connected"] and bus["losses"] == 1 and bus["down_s"] > 0
    time.sleep(max(0.0, killed_at + 2.5 - time.time()))  # the bus stays down 2.5 s

    restarted_at = time.time()
    _, server = start_nats(tmp_path, port=port)  # the same port and store: the stream is kept
    started(stack, server)
    page.locator("#st-bus-lost").wait_for(state="hidden", timeout=PAGE_WAIT_MS)
    page.locator("#st-stale").wait_for(state="hidden", timeout=PAGE_WAIT_MS)
    back_at = time.time()
    # the outage as the page and the status tell it: at least the time the server was down,
    # at most until the page saw the bus again
    shown = re.search(r"bus gap (\d+\.\d) s", page.locator("#st-bus").inner_text())
    assert shown, page.locator("#st-bus").inner_text()
    bus = status(address)["bus"]
    assert bus["connected"] and bus["down_s"] is None and bus["losses"] == 1
    gap_s = bus["last_gap_s"]
    assert restarted_at - killed_at - 0.1 <= gap_s <= back_at - killed_at
    assert float(shown[1]) == pytest.approx(gap_s, abs=0.051)
    assert killed_at < bus["last_gap_end"] <= back_at
    assert bus["missed"] == 0  # the stream lost nothing it held
    # the engine held what it could not publish and published it when the bus was back:
    # its next status (4 a second) says how many came late, and that none was lost
    until(lambda: status(address)["bus"]["engine"]["delayed"] > 0, timeout_s=10,
          say="the engine's late publishes in the display's status")  # fmt: skip
    assert status(address)["bus"]["engine"]["failed"] == 0
    assert flying.process.wait(60) == 0  # the rest of the flight
    with (tmp_path / "sent.csv").open() as sent_file:
        sent = [float(row["t"]) for row in csv.DictReader(sent_file)]
    until(lambda: frames_at(address) >= len(sent), timeout_s=10,
          say="the last datagrams reach the engine")  # fmt: skip
    assert engine.stop() == 0
    (folder,) = [p for p in (tmp_path / "rec").iterdir() if p.is_dir()]
    recorded = read_recording(folder).frames["t"]
    assert len(sent) >= 12 * 40 and list(recorded) == pytest.approx(sent, abs=1e-6)
    # the display filled the gap from the stream: its history (what a page opened now is
    # sent) holds every frame the engine took, the outage's too, in order
    with connect(address.replace("http", "ws") + "ws") as socket_:
        first = [socket_.recv(timeout=10) for _ in range(2)]
    assert json.loads(first[0])["type"] == "session"
    history = [f["src"] for f in json.loads(first[1])["frames"]]
    assert history == [round(t_s, 6) for t_s in sent]


def test_c_the_engine_killed_the_pages_go_stale_and_a_new_engine_resumes(
    bank: ModelBank, stream: str, tmp_path: Path, stack: contextlib.ExitStack, browser: Browser
) -> None:
    url, server = start_nats(tmp_path)
    started(stack, server)
    (tmp_path / "first").mkdir()
    engine, udp = start_engine(bank, url, tmp_path / "first")
    started(stack, engine)
    display, address = start_display(url, stream, tmp_path / "display.stderr")
    started(stack, display)
    watching = viewer(stack, address)
    page = page_on(stack, browser, address)
    flying = started(stack, sim(udp, tmp_path / "sim.stderr"))
    until(lambda: frames_at(address) >= 80, timeout_s=30, say="frames at the display")
    page.wait_for_function("() => overplot.store.t.length >= 40", timeout=PAGE_WAIT_MS)
    assert page.locator("#st-stale").is_hidden()
    sessions = len(watching.of("session"))
    epoch = json.loads(watching.of("session")[-1])["epoch"]

    engine.stop(how=signal.SIGKILL)
    flying.stop()
    page.locator("#st-stale").wait_for(state="visible", timeout=PAGE_WAIT_MS)
    then = status(address)
    time.sleep(1.0)
    now = status(address)
    bus = now["bus"]
    # the data age grows with the clock: the bus's lag, the engine's silence, the telemetry's
    # age as the engine last told it, and the status says stale as the page does
    for age in (lambda s: s["bus"]["lag_s"], lambda s: s["bus"]["engine_age_s"],
                lambda s: s["telemetry"]["data_age_s"]):  # fmt: skip
        assert age(now) >= age(then) + 0.9 and age(now) > 1.0
    assert now["telemetry"]["stale"] is True
    assert bus["connected"] and bus["losses"] == 0  # the bus is fine: the engine is gone
    age = page.locator("#st-age").inner_text()
    assert re.match(r"^\d+\.\d s$", age) and float(age[:-2]) >= 1.0, age

    (tmp_path / "again").mkdir()
    engine, udp = start_engine(bank, url, tmp_path / "again")
    started(stack, engine)
    started(stack, sim(udp, tmp_path / "sim-again.stderr"))
    # a new epoch reaches the display and its page, and the new engine's frames flow there
    until(lambda: len(watching.of("session")) > sessions, timeout_s=20, say="a new session")
    assert json.loads(watching.of("session")[-1])["epoch"] > epoch
    page.locator("#st-stale").wait_for(state="hidden", timeout=PAGE_WAIT_MS)
    page.wait_for_function(
        "(e) => overplot.store.session.epoch > e && overplot.store.t.length >= 40",
        arg=epoch, timeout=PAGE_WAIT_MS,
    )  # fmt: skip
    until(lambda: frames_at(address) >= 80, timeout_s=30, say="the new engine's frames")
    now = status(address)
    bus = now["bus"]
    assert bus["lag_s"] < LIVE_S and bus["engine_age_s"] < LIVE_S and bus["missed"] == 0
    assert bus["engine"]["connected"] and now["telemetry"]["stale"] is False
