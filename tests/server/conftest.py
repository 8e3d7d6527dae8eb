"""Fixtures of the display tests: a model bank of the demo aircraft, a flown script, a feeder
that streams it over UDP at 40 Hz, and a running display server on loopback ports of its own.

Every server here binds 127.0.0.1 on port 0 (the system picks a free port) and is stopped by
its fixture; every loop in these tests is bounded in time. The browser tests share Debian's
chromium, headless, driven by Playwright (``browser``), and one check that the panels drew.
"""

from __future__ import annotations

import json
import threading
import time
import urllib.error
import urllib.parse
import urllib.request
from collections.abc import Callable, Iterator, Mapping
from contextlib import AbstractContextManager, contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from playwright.sync_api import Browser, Page, ViewportSize, sync_playwright

from overplot.bank.bank import ModelBank
from overplot.channels import Schema
from overplot.pool import DataPool
from overplot.server.app import create_app
from overplot.server.run import ServerThread
from overplot.sim.flight import TELEMETRY_CHANNELS
from overplot.sim.pilot import script
from overplot.sim.run import fly
from overplot.sim.sinks import TelemetrySinks
from overplot.telemetry.frame import Frame, float32_exact
from overplot.telemetry.sources import TelemetryIn

TESTPOINT = "DEMO-TP1-600FPS-H10K"
OTHER_TESTPOINT = "DEMO-TP2-500FPS-H05K"
TOKEN = "test-operator-token"
PERIOD_S = 0.025  # 40 Hz
QUIET_END_S = 4.0  # x29-fig6 is trimmed and hands-off until the first doublet at 5 s
ARTIFACTS = Path(__file__).parent / "artifacts"  # screenshots for a person to look at
VIEWPORT: ViewportSize = {"width": 1600, "height": 1000}  # the browser tests' window
CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]

Flown = list[tuple[float, dict[str, float]]]


@pytest.fixture(scope="session")
def bank(demo_bank: ModelBank) -> ModelBank:
    """The demo model bank of tests/conftest.py (TESTPOINT and OTHER_TESTPOINT)."""
    return demo_bank


@pytest.fixture(scope="session")
def flown() -> Flown:
    """The x29-fig6 script flown by the simulator (22 s at 40 Hz, instrumented)."""
    return fly(script("x29-fig6")).frames


@pytest.fixture(scope="session")
def flight_frames(flown: Flown) -> list[Frame]:
    """The flown script as telemetry frames (float32-exact, as the datagram carries them)."""
    schema = Schema.of(TELEMETRY_CHANNELS)
    return [
        Frame(t, schema, float32_exact(np.array([values[c] for c in schema.names])), seq=k)
        for k, (t, values) in enumerate(flown)
    ]


class Feeder:
    """Streams a flown script at 40 Hz in a thread, source time going on across loops.

    ``quiet()`` loops the trimmed first ``QUIET_END_S`` of the script (to initialize on);
    ``release(from_s)`` flies the script from ``from_s``; ``pause()`` stops sending (the
    data goes stale) and ``resume()`` goes on; ``restart()`` sends time from zero again.
    """

    def __init__(self, flown: Flown, send: Callable[[float, Mapping[str, float]], None]) -> None:
        self._flown = flown
        self._send = send
        self._index = 0
        self._quiet = False
        self.sent = 0
        self.t_s = -PERIOD_S
        self._lock = threading.Lock()
        self._paused = threading.Event()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="test-feeder", daemon=True)

    @property
    def script_t_s(self) -> float:
        """Where in the script the feeder is, s."""
        return self._index * PERIOD_S

    def start(self) -> Feeder:
        self._thread.start()
        return self

    def quiet(self) -> None:
        with self._lock:
            self._quiet = True
            self._index = 0

    def release(self, from_s: float = QUIET_END_S) -> None:
        with self._lock:
            self._quiet = False
            self._index = round(from_s / PERIOD_S)

    def pause(self) -> None:
        self._paused.set()

    def restart(self) -> None:
        """The source starts again: its time from zero, as a restarted sender's."""
        with self._lock:
            self.t_s = -PERIOD_S

    def resume(self) -> None:
        self._paused.clear()

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(5.0)

    def _run(self) -> None:
        next_at = time.monotonic()
        quiet_frames = round(QUIET_END_S / PERIOD_S)
        while not self._stop.is_set():
            if self._paused.is_set():
                time.sleep(0.005)
                next_at = time.monotonic()
                continue
            with self._lock:
                _, values = self._flown[self._index]
                self._index += 1
                end = quiet_frames if self._quiet else len(self._flown)
                if self._index >= end:
                    self._index = 0
                self.t_s += PERIOD_S
                t_s = round(self.t_s, 6)
            self._send(t_s, values)
            self.sent += 1
            next_at += PERIOD_S
            wait = next_at - time.monotonic()
            if wait > 0:
                time.sleep(wait)


@dataclass
class Running:
    """A display server on loopback with its feeder, and plain HTTP helpers."""

    url: str
    token: str
    pool: DataPool[Frame]
    thread: ServerThread
    feeder: Feeder
    report_dir: Path
    udp: tuple[str, int]

    def request(
        self,
        method: str,
        path: str,
        *,
        body: bytes | None = None,
        token: str | None = None,
        content_type: str | None = "application/json",
    ) -> tuple[int, Any]:
        headers = {}
        if token is not None:
            headers["X-Operator-Token"] = token
        if body is not None and content_type is not None:
            headers["Content-Type"] = content_type
        req = urllib.request.Request(
            self.url + path.lstrip("/"), data=body, method=method, headers=headers
        )
        try:
            with urllib.request.urlopen(req, timeout=5) as answer:
                return answer.status, json.loads(answer.read() or b"null")
        except urllib.error.HTTPError as err:
            return err.code, json.loads(err.read() or b"null")

    def get(self, path: str, **options: Any) -> tuple[int, Any]:
        return self.request("GET", path, **options)

    def post(self, path: str, payload: Any = None, **options: Any) -> tuple[int, Any]:
        body = (
            payload
            if isinstance(payload, bytes) or payload is None
            else json.dumps(payload).encode()
        )
        return self.request("POST", path, body=body, **options)

    def status(self) -> dict[str, Any]:
        code, body = self.get("/api/status")
        assert code == 200, body
        return dict(body)

    def initialize_when_quiet(self, settle_s: float = 1.5) -> dict[str, Any]:
        """Fly the quiet part, let the trim window fill, then initialize as the operator."""
        self.feeder.quiet()
        time.sleep(settle_s)
        code, body = self.post("/api/initialize", {}, token=self.token)
        assert code == 200, body
        return dict(body)

    def fly_doublets(self) -> None:
        """Initialize when quiet, then fly the script's doublets (5 s to 15 s of x29-fig6)."""
        self.initialize_when_quiet()
        self.feeder.release()


StartDisplay = Callable[..., AbstractContextManager[Running]]
# A display stops once its printer has finished the hard copies it queued (nothing is lost):
# a few seconds each, more on a loaded machine.
STOP_S = 60.0


@pytest.fixture(scope="session")
def start_display(
    bank: ModelBank, flown: Flown, tmp_path_factory: pytest.TempPathFactory
) -> StartDisplay:
    """A context manager that runs a display (its options are ``create_app``'s) and a
    feeder sending the flown script to its UDP receiver; both are stopped on exit."""

    @contextmanager
    def start(**options: Any) -> Iterator[Running]:
        report_dir = tmp_path_factory.mktemp("reports")
        pool: DataPool[Frame] = DataPool()
        options.setdefault("testpoint", TESTPOINT)
        app = create_app(
            bank=bank, frames=pool, operator_token=TOKEN, report_dir=report_dir, **options
        )
        thread = ServerThread(
            app, host="127.0.0.1", port=0, telemetry=TelemetryIn(udp_port=0)
        ).start()
        assert thread.server is not None
        host, port = thread.server.udp_address()
        sinks = TelemetrySinks(
            Schema.of(TELEMETRY_CHANNELS), frame_rate_hz=40.0, udp=f"{host}:{port}"
        )
        feeder = Feeder(flown, sinks.send).start()
        try:
            yield Running(thread.url, TOKEN, pool, thread, feeder, report_dir, (host, port))
        finally:
            feeder.stop()
            sinks.close()
            thread.stop(timeout_s=STOP_S)

    return start


def wait_for(
    condition: Callable[[], object], *, timeout_s: float = 5.0, what: str = "condition"
) -> None:
    """Poll ``condition`` every 20 ms until it is true; fail after ``timeout_s``."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return
        time.sleep(0.02)
    raise AssertionError(f"{what} not met within {timeout_s} s")


@pytest.fixture(scope="session")
def wait() -> Callable[..., None]:
    return wait_for


@pytest.fixture(scope="module")
def browser() -> Iterator[Browser]:
    """Debian's chromium, headless (the one ``.ci/run`` installs), for one test module."""
    if not CHROMIUM.exists():
        pytest.fail(
            f"the browser tests drive Debian's chromium at {CHROMIUM}: apt-get install chromium"
        )
    with sync_playwright() as pw:
        launched = pw.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        yield launched
        launched.close()


class PageProbe:
    """What the browser tests read off a page: its frame rate and what its panels drew, from
    the page's probe (js/bench_probe.js: its counters on ``window.overplot``)."""

    @staticmethod
    def goto(page: Page, url: str, **params: str) -> None:
        """Open the display at ``url`` with its probe: ``?probe`` in the address has the page
        load js/bench_probe.js (as the benchmark does); ``params`` go in the address too."""
        page.goto(f"{url}?{urllib.parse.urlencode({'probe': '', **params})}")

    @staticmethod
    def frame_rate(page: Page, seconds: float = 3.0) -> float:
        """Frame messages a second that reached the page's script, by the page's clock."""
        return float(
            page.evaluate(
                """(ms) => new Promise((done) => {
                    const n0 = overplot.stats.frames, t0 = performance.now();
                    setTimeout(() => done((overplot.stats.frames - n0) / ((performance.now() - t0) / 1000)), ms);
                })""",
                seconds * 1000,
            )
        )

    @staticmethod
    def dark_pixels(page: Page) -> list[int]:
        """How many dark pixels each panel's canvases hold (the chart and the pen's strip):
        a panel that drew its axes, grid and a trace has hundreds."""
        return list(
            page.evaluate(
                """() => [...document.querySelectorAll('.panel')].map((panel) => {
                    let n = 0;
                    for (const c of panel.querySelectorAll('canvas')) {
                        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
                        for (let i = 0; i < d.length; i += 4) if (d[i + 3] > 0 && d[i] < 100) n++;
                    }
                    return n;
                })"""
            )
        )


@pytest.fixture(scope="session")
def probe() -> PageProbe:
    return PageProbe()


OpenPage = Callable[..., AbstractContextManager[Page]]


@pytest.fixture(scope="module")
def open_page(browser: Browser) -> OpenPage:
    """A context manager: a page of the display at ``url`` with its probe (``params`` go in
    the address: ``token``, ``stream``), in a browser context of its own closed on exit, its
    script's errors appended to ``errors``, yielded once frames have reached it."""

    @contextmanager
    def open_(
        url: str, errors: list[str], *, viewport: ViewportSize = VIEWPORT, **params: str
    ) -> Iterator[Page]:
        context = browser.new_context(viewport=viewport)
        try:
            page = context.new_page()
            page.on("pageerror", lambda err: errors.append(str(err)))
            PageProbe.goto(page, url, **params)
            page.wait_for_function("() => window.overplot && overplot.stats.frames > 5")
            yield page
        finally:
            context.close()

    return open_


@pytest.fixture(scope="module")
def stream(bank: ModelBank) -> str:
    """The bus tests' stream: the engine's default name, the test point's aircraft (or
    ``demo``)."""
    aircraft = {e["testpoint"]: e.get("aircraft") for e in bank.entries}[TESTPOINT]
    return str(aircraft or "demo")
