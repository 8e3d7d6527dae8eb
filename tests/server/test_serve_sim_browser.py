"""``overplot serve`` with ``overplot sim`` streaming into it, as a user runs them: both commands
in subprocesses of their own, talking over loopback UDP, and the page in Debian's chromium
(headless, driven by Playwright). Issue 7's "done when", over both telemetry paths:

- Chapter 10 over UDP, x29-fig6 until its elevator rap (19.5 s of its 22): 40 frames a
  second reach the page, eight panels draw, the status bar names the test point and the
  rate; the operator initializes through the page's token form during the quiet start,
  predictions follow, the elevator rap raises a rate-saturation event on the page; what the
  page holds equals the same flight flown in this process, to the wire's resolution;
  ``/api/status`` counts every frame sent so far accepted and none refused. The screenshot
  is kept in tests/server/artifacts/. (The hard copies' list: test_server_browser.)
- The overplot datagram, a few seconds of it: 40 frames a second and eight panels drawn.

Every process started here binds 127.0.0.1 (the ports: 0, the system's choice, which
``serve`` prints), is stopped on the way out, and every wait is bounded in time.
"""

from __future__ import annotations

import contextlib
import json
import time
import urllib.request
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from playwright.sync_api import (
    Browser,
    ConsoleMessage,
    Page,
    ViewportSize,
)
from playwright.sync_api import Error as PlaywrightError

from overplot.bank.bank import ModelBank
from overplot.server.messages import DECIMALS
from overplot.sim.pilot import script
from overplot.sim.run import fly
from processes import Process

TESTPOINT = "DEMO-TP1-600FPS-H10K"
TOKEN = "serve-sim-operator-token"
VIEWPORT: ViewportSize = {"width": 1600, "height": 1000}
ARTIFACTS = Path(__file__).parent / "artifacts"
MIN_FRAME_RATE_HZ = 38.0  # issue 7: the page keeps up with 40 Hz telemetry
PERIOD_S = 0.025  # x29-fig6 at 40 Hz
INIT_WINDOW_S = 0.5  # the trim is the mean over this much flight before initialize (the default)
WIRE = 0.5 * 10.0**-DECIMALS  # the largest rounding of a value on the wire (messages.DECIMALS)


@dataclass(frozen=True)
class Transport:
    """A telemetry path: the receiver's name in the status, and the flag of both commands."""

    receiver: str
    flag: str


CH10 = Transport("ch10-udp", "--ch10-udp")
DATAGRAM = Transport("udp", "--udp")


@dataclass
class Live:
    """A running ``serve`` and ``sim`` and the page watching them."""

    url: str
    serve: Process
    sim: Process
    page: Page
    errors: list[str] = field(default_factory=list)

    def status(self) -> dict[str, Any]:
        with urllib.request.urlopen(self.url + "api/status", timeout=5) as answer:
            return dict(json.loads(answer.read()))


@contextlib.contextmanager
def live(
    transport: Transport, *, bank: ModelBank, browser: Browser, tmp_path: Path, probe: Any
) -> Iterator[Live]:
    """``overplot serve`` receiving on ``transport``, a page open on it (before any data), then
    ``overplot sim`` streaming x29-fig6 into it, paced in real time. Yields once the page has
    its first frames; stops the simulator, the page and the server on the way out."""
    with contextlib.ExitStack() as stack:
        serve = Process(
            ["serve", "--models", str(bank.folder), transport.flag, "0", "--port", "0",
             "--token", TOKEN, "--testpoint", TESTPOINT, "--no-reports"],  # hard copies: elsewhere
            tmp_path / "serve.stderr",
        )  # fmt: skip
        stack.callback(serve.stop)
        url = serve.wait_line(r"^overplot display: (http://127\.0\.0\.1:\d+/) ", timeout_s=30)[1]
        port = serve.wait_line(
            rf"^telemetry {transport.receiver}: listening on 127\.0\.0\.1:(\d+)$", timeout_s=5
        )[1]
        serve.wait_line(r"^operator token: from flag$", timeout_s=5)

        context = browser.new_context(viewport=VIEWPORT)
        stack.callback(context.close)
        page = context.new_page()
        errors: list[str] = []
        page.on("pageerror", lambda err: errors.append(f"page error: {err}"))

        def console(message: ConsoleMessage) -> None:
            if message.type == "error":
                errors.append(f"console: {message.text}")

        page.on("console", console)
        probe.goto(page, url)
        page.wait_for_function("() => window.overplot !== undefined", timeout=10_000)

        sim = Process(  # seed 0: fly()'s default, as conftest's ``flown`` flies it
            ["sim", "--script", "x29-fig6", "--seed", "0", transport.flag, f"127.0.0.1:{port}"],
            tmp_path / "sim.stderr",
        )  # fmt: skip
        stack.callback(sim.stop)
        try:
            page.wait_for_function("() => overplot.stats.frames > 5", timeout=30_000)
        except Exception as exc:
            raise AssertionError(
                f"no frames reached the page; sim stderr:\n{sim.stderr()}\n"
                f"serve stderr:\n{serve.stderr()}"
            ) from exc
        yield Live(url, serve, sim, page, errors)
        assert errors == [], errors


def assert_live_display(page: Page, probe: Any) -> float:
    """40 frames a second reach the page and its eight panels draw; returns the rate, Hz."""
    rate = probe.frame_rate(page)
    assert rate >= MIN_FRAME_RATE_HZ, f"{rate:.1f} frames/s reached the page"
    # every panel has drawn: axes, grid and at least one trace
    inked = probe.dark_pixels(page)
    assert len(inked) == 8 and min(inked) > 500, inked
    assert page.inner_text("#st-testpoint") == TESTPOINT
    # the server's measure of the telemetry's rate (over its last 2 s, pushed to the page
    # every so often): near 40 Hz once a stall of the loaded machine has left its window
    try:
        page.wait_for_function(
            """() => {
                const shown = document.getElementById('st-rate').textContent;
                return /^\\d+\\.\\d Hz$/.test(shown) && Math.abs(parseFloat(shown) - 40) <= 2;
            }""",
            timeout=5000,
        )
    except PlaywrightError as exc:
        raise AssertionError(f"the status bar shows {page.inner_text('#st-rate')!r}") from exc
    return rate


def stored(page: Page) -> dict[str, Any]:
    """What the page's store holds: the time and maneuver columns, the measured columns by
    channel, the linear prediction's, and the session (its trim and time of initialize); the
    traces' breaks (store.js: a sample of nulls where frames did not come) left out."""
    return dict(
        page.evaluate(
            """() => {
                const s = overplot.store, names = s.session.channels.map((c) => c.name);
                const kept = (column) => column.filter((_, i) => s.maneuver[i] !== null);
                const by = (cols) => Object.fromEntries(names.map((n, k) => [n, kept(cols[k])]));
                return {t: kept(s.t), maneuver: kept(s.maneuver), flight: by(s.flight), linear: s.pred.linear ? by(s.pred.linear) : {},
                        trim: s.session.trim, t_init: s.session.t_init,
                        predicted: names.filter((n, k) => s.session.channels[k].predicted.length)};
            }"""
        )
    )


def newest_t(page: Page) -> float:
    return float(page.evaluate("overplot.store.newestTime() ?? -1"))


def as_carried(value: float) -> float:
    """A simulator value as Chapter 10's PCM carries it (IEEE 754 float32, docs/chapter10.md)."""
    return float(np.float32(value))


def test_ch10_from_sim_overplots_live_in_the_browser(
    bank: ModelBank,
    browser: Browser,
    tmp_path: Path,
    probe: Any,
) -> None:
    started = time.monotonic()
    flown = fly(script("x29-fig6"))  # the same flight, flown here (seed 0, as ``sim`` flies it)
    flight = {round(t, 6): values for t, values in flown.frames}
    with live(CH10, bank=bank, browser=browser, tmp_path=tmp_path, probe=probe) as run:
        page = run.page
        assert "NOT INITIALIZED" in page.inner_text("#init-banner")
        # the pilot holds trim until the first doublet at 5 s: the operator signs in through
        # the token form, and initializes on a full trim window
        page.fill("#token", TOKEN)
        page.click("#token-form button")
        page.wait_for_function(
            "() => document.getElementById('role').textContent === 'Operator'", timeout=5000
        )
        page.wait_for_function("() => overplot.store.newestTime() >= 1.5", timeout=10_000)
        before = stored(page)
        page.click("#initialize")
        page.wait_for_function(
            "() => !document.body.classList.contains('not-initialized')", timeout=3000
        )
        assert newest_t(page) < 4.0, "initialized after the quiet start"
        rate = assert_live_display(page, probe)
        page.wait_for_function(
            "() => overplot.store.pred.linear[overplot.store.channelIndex('q_dps')]"
            ".slice(-5).every((v) => v !== null)",
            timeout=3000,
        )
        # the elevator rap (18.3 s) drives the actuator into its rate limit
        page.wait_for_function("() => overplot.store.newestTime() >= 19.5", timeout=30_000)
        page.wait_for_function(
            "() => overplot.store.events.some((e) => e.kind === 'rate_saturation')", timeout=3000
        )
        saturation = page.evaluate(
            "overplot.store.events.filter((e) => e.kind === 'rate_saturation')"
        )
        ARTIFACTS.mkdir(exist_ok=True)
        page.screenshot(path=str(ARTIFACTS / "serve-sim-ch10.png"))
        after = stored(page)

        # every frame sent so far accepted, none refused: the server's count lies between the
        # frames up to the page's newest before it was read and up to the newest a moment after
        # (the flight goes on; stopped here, once the rap's event has reached the page)
        sent_before = round(newest_t(page) / PERIOD_S) + 1
        status = run.status()
        page.wait_for_timeout(300)  # the frames the server had taken reach the page
        sent_after = round(newest_t(page) / PERIOD_S) + 1
        telemetry = status["telemetry"]
        counters = {s["name"]: s["counters"] for s in telemetry["sources"]}["ch10-udp"]
        assert sent_before <= telemetry["frames_accepted"] <= sent_after, (sent_before, telemetry)
        assert counters["frames"] == telemetry["frames_accepted"], counters
        assert telemetry["rejected"] == {} and telemetry["rejected_total"] == 0, telemetry
        assert status["testpoint"] == TESTPOINT
        skipped = sum(v["dropped"] for v in status["viewer_queues"])  # this page's, by fan-out

    # The detector's event overlaps a rate limit the simulator's actuator reached.
    limited = [
        (lim["t_start"], lim["t_end"])
        for lim in flown.truth["limits"]
        if lim["surface"] == "elevator_deg" and lim["kind"] == "rate"
    ]
    assert limited
    assert any(
        e["channel"] == "elevator_deg" and e["t_start"] <= b + 0.1 and (e["t_end"] or 99) >= a
        for e in saturation
        for a, b in limited
    ), (saturation, limited)
    # The maneuvers start with the pilot's inputs: the doublets at 5 s, the rap at 18 s.
    starts = {m: after["t"][after["maneuver"].index(m)] for m in (1, 2)}
    assert 5.0 <= starts[1] <= 5.3 and 18.0 <= starts[2] <= 18.15, starts
    # Before initialize the page holds the absolute values: the flight's, as float32, on the
    # wire's decimals (the columns the telemetry carries; the server's own surface rates are
    # tested against central differences in test_server_derived).
    assert len(before["t"]) >= 60 and before["t"][0] == 0.0, before["t"][:3]
    carried = set(next(iter(flight.values())))
    for k, t_s in enumerate(before["t"]):
        for channel, column in before["flight"].items():
            if channel not in carried:
                continue
            expected = round(as_carried(flight[round(t_s, 6)][channel]), DECIMALS)
            assert column[k] == expected, (t_s, channel, column[k], expected)
    # The trim is the mean of the flight over the window before initialize.
    t_init = after["t_init"]
    window = [v for t, v in flight.items() if t_init - INIT_WINDOW_S - 1e-9 <= t <= t_init + 1e-9]
    assert len(window) == round(INIT_WINDOW_S / PERIOD_S) + 1
    for channel in after["predicted"]:
        mean = float(np.mean([as_carried(v[channel]) for v in window]))
        assert abs(after["trim"][channel] - mean) <= WIRE + 1e-9, (channel, after["trim"], mean)
    # After it: measured minus trim, from initialize through the rap.
    times = after["t"]
    assert times[0] <= t_init + 0.05 and times[-1] >= 19.5, (times[0], times[-1])
    # A page that falls behind (its script busy for more than the fan-out's window, as when
    # the panels start again at initialize on a loaded machine) is sent the newest frames and
    # loses the older ones, by design: most of them, all on the model's ticks, must be there.
    ticks = (np.array(times) - t_init) / PERIOD_S
    assert np.allclose(ticks, np.round(ticks), atol=1e-4), "a sample off the model's ticks"
    missing = round(ticks[-1]) + 1 - len(times)
    gaps = [(times[k], times[k + 1]) for k in np.flatnonzero(np.diff(ticks) > 1.5)]
    assert missing <= 0.05 * len(times), f"{missing} of {round(ticks[-1]) + 1} frames missing"
    assert missing <= skipped, f"{missing} frames missing, {skipped} skipped by the server"
    for k, t_s in enumerate(times):
        for channel, column in after["flight"].items():
            if channel not in carried:
                continue
            expected = as_carried(flight[round(t_s, 6)][channel]) - after["trim"][channel]
            assert abs(column[k] - expected) <= 2 * WIRE + 1e-9, (t_s, channel, column[k])
    # the linear prediction follows the doublets: it moves, and stays near the flight
    q_linear = np.array(after["linear"]["q_dps"], dtype=float)
    q_flight = np.array(after["flight"]["q_dps"], dtype=float)
    doublets = (np.array(times) >= 5.0) & (np.array(times) <= 12.0)
    assert np.nanmax(np.abs(q_linear[doublets])) > 2.0
    assert np.nanmax(np.abs(q_linear[doublets] - q_flight[doublets])) < 0.5 * np.nanmax(
        np.abs(q_flight[doublets])
    )
    print(
        f"ch10: {rate:.1f} frames/s on the page, {missing} frames missing after initialize "
        f"(gaps {gaps}; the server skipped {skipped} for the page), "
        f"{time.monotonic() - started:.1f} s"
    )


def test_datagrams_from_sim_draw_live_in_the_browser(
    bank: ModelBank, browser: Browser, tmp_path: Path, probe: Any
) -> None:
    started = time.monotonic()
    with live(DATAGRAM, bank=bank, browser=browser, tmp_path=tmp_path, probe=probe) as run:
        rate = assert_live_display(run.page, probe)
        telemetry = run.status()["telemetry"]
        assert telemetry["rejected_total"] == 0, telemetry
        assert [s["name"] for s in telemetry["sources"]] == ["udp"]
    print(f"datagram: {rate:.1f} frames/s on the page, {time.monotonic() - started:.1f} s")
