"""The page in a real browser (Debian's chromium, headless, driven by Playwright): panels that
draw, 40 frames a second, the stale badge, initialize, the watcher's disabled controls, three
viewers at once, layouts, and screenshots kept in tests/server/artifacts/ for a person to look
at. The tests run in this order against one server: the later ones rely on the initialize.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from playwright.sync_api import Browser, Page, ViewportSize

from overplot import palette
from overplot.channels import validate_name
from overplot.errors import ChannelNameError

ARTIFACTS = Path(__file__).parent / "artifacts"
VIEWPORT: ViewportSize = {"width": 1600, "height": 1000}
DEFAULT_CHANNELS = [
    "q_dps",
    "alpha_deg",
    "nz_g",
    "theta_deg",
    "elevator_deg",
    "beta_deg",
    "p_dps",
    "r_dps",
]


@pytest.fixture(scope="module")
def running(start_display: Callable[..., Any]) -> Iterator[Any]:
    with start_display() as server:
        (server.report_dir / "maneuver-001.pdf").write_bytes(b"%PDF-1.4 first maneuver")
        yield server


class Viewers:
    """The pages opened by a test, each in a browser context of its own (its own storage),
    with the errors its scripts raised."""

    def __init__(self, browser: Browser, running: Any, probe: Any) -> None:
        self.browser = browser
        self.running = running
        self.probe = probe
        self.contexts: list[Any] = []
        self.errors: list[str] = []

    def open(self, *, token: str | None = None, context: Any = None) -> Page:
        if context is None:
            context = self.browser.new_context(viewport=VIEWPORT, accept_downloads=True)
            self.contexts.append(context)
        page = context.new_page()
        page.on("pageerror", lambda err: self.errors.append(f"page error: {err}"))
        page.on("console", lambda m: m.type == "error" and self.errors.append(f"console: {m.text}"))
        self.probe.goto(page, self.running.url, **({"token": token} if token else {}))
        page.wait_for_function(
            "() => window.overplot && overplot.stats.frames > 5 && overplot.stats.draws > 2"
        )
        return page

    def close(self) -> None:
        for context in self.contexts:
            context.close()


@pytest.fixture
def viewers(browser: Browser, running: Any, probe: Any) -> Iterator[Viewers]:
    opened = Viewers(browser, running, probe)
    yield opened
    opened.close()
    assert opened.errors == []


def recent(page: Page, channel: str, n: int = 20) -> list[float]:
    """The newest ``n`` measured values of ``channel`` in the page's store."""
    return list(
        page.evaluate(
            "([name, n]) => { const s = overplot.store; return s.flight[s.channelIndex(name)].slice(-n); }",
            [channel, n],
        )
    )


def test_eight_panels_draw_their_traces(viewers: Viewers, probe: Any) -> None:
    page = viewers.open()
    assert page.locator(".panel canvas:not(.ink)").count() == 8
    assert (
        page.eval_on_selector_all(".panel select.channel", "els => els.map(e => e.value)")
        == DEFAULT_CHANNELS
    )
    assert page.locator("#init-banner").is_visible() and "NOT INITIALIZED" in page.inner_text(
        "#init-banner"
    )
    # every panel has drawn: axes, grid and at least one trace
    inked = probe.dark_pixels(page)
    assert len(inked) == 8 and min(inked) > 500, inked
    assert page.locator("#reports a", has_text="maneuver-001.pdf").count() == 1
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / "display-not-initialized.png"))


def test_the_page_receives_40_frames_a_second(viewers: Viewers, probe: Any) -> None:
    page = viewers.open()
    assert probe.frame_rate(page) >= 38.0


def test_the_stale_badge_comes_when_the_source_stops_and_goes_when_it_resumes(
    viewers: Viewers, running: Any
) -> None:
    page = viewers.open()
    badge = page.locator("#st-stale")
    page.wait_for_timeout(300)
    assert badge.is_hidden()
    running.feeder.pause()
    started = time.monotonic()
    badge.wait_for(state="visible", timeout=2000)
    appeared_after_s = time.monotonic() - started
    assert page.evaluate("document.body.classList.contains('stale')")
    running.feeder.resume()
    badge.wait_for(state="hidden", timeout=2000)
    assert appeared_after_s < 0.5  # 3 frame periods is 75 ms; the rest is the page's timer


def test_a_viewer_without_the_token_cannot_initialize(viewers: Viewers, running: Any) -> None:
    page = viewers.open()
    for control in ("#initialize", "#halt", "#testpoint"):
        assert page.locator(control).is_disabled(), control
    assert page.inner_text("#role") == "Watching"
    forced = page.evaluate(
        """() => fetch('/api/initialize', {method: 'POST', headers: {'Content-Type': 'application/json'},
                body: '{}'}).then(async (r) => [r.status, (await r.json()).error])"""
    )
    assert forced[0] == 403 and "needs the operator token" in forced[1]
    viewers.errors.remove(
        "console: Failed to load resource: the server responded with a status of 403 (Forbidden)"
    )
    page.fill("#token", "not-the-token")
    page.click("#token-form button")
    page.wait_for_function(
        "() => document.getElementById('message').textContent.includes(`not an operator's or engineer's token`)"
    )
    assert page.locator("#initialize").is_disabled()
    assert running.status()["initialized"] is False


def test_initialize_zeroes_the_offsets(viewers: Viewers, running: Any) -> None:
    page = viewers.open(token=running.token)
    assert "token" not in page.url  # taken from the link, then out of the address bar
    page.wait_for_function("() => document.getElementById('role').textContent === 'Operator'")
    running.feeder.quiet()  # the pilot's call: trimmed, hands off
    page.wait_for_timeout(1500)
    before = {c: recent(page, c) for c in ("nz_g", "alpha_deg", "theta_deg")}
    assert abs(sum(before["nz_g"]) / 20 - 1.0) < 0.05  # absolute: level flight is +1 g
    page.click("#initialize")
    page.wait_for_function(
        "() => !document.body.classList.contains('not-initialized')", timeout=3000
    )
    page.wait_for_function("() => overplot.store.t.length > 30")
    for channel, limit in (("nz_g", 0.05), ("alpha_deg", 0.3), ("theta_deg", 0.3)):
        after = recent(page, channel)
        assert abs(sum(after) / len(after)) < limit, (channel, after)
        assert abs(sum(before[channel]) / 20) > 0.9  # it was not zero before
    assert page.locator("#init-banner").is_hidden()
    assert "from trim" in page.inner_text(".panel[data-index='2'] .trim")
    linear = page.evaluate(
        "overplot.store.pred.linear[overplot.store.channelIndex('q_dps')].slice(-5)"
    )
    assert all(v is not None and abs(v) < 0.5 for v in linear)
    assert page.locator("#halt").is_enabled()


def test_three_viewers_at_once_all_stay_current(viewers: Viewers, running: Any) -> None:
    running.feeder.release()  # the doublets and the rap, from the end of the quiet part
    pages = [viewers.open() for _ in range(3)]
    # all three measured over the same 3 s, each by its own clock
    for page in pages:
        page.evaluate(
            "() => { window.__n0 = overplot.stats.frames; window.__t0 = performance.now(); }"
        )
    time.sleep(3.0)
    rates = [
        page.evaluate("() => (overplot.stats.frames - __n0) / ((performance.now() - __t0) / 1000)")
        for page in pages
    ]
    assert min(rates) >= 38.0, rates
    for page in pages:
        behind_s = running.feeder.t_s - page.evaluate("overplot.stats.lastFrame.src")
        assert behind_s < 0.25, behind_s
    assert running.status()["viewers"] >= 3


def test_layouts_are_kept_per_browser_and_travel_in_files(viewers: Viewers, tmp_path: Path) -> None:
    page = viewers.open()
    page.select_option(".panel[data-index='0'] select.channel", "p_dps")
    page.select_option("#window", "10")
    page.reload()
    page.wait_for_function("() => window.overplot && overplot.stats.draws > 2")
    assert page.input_value(".panel[data-index='0'] select.channel") == "p_dps"
    assert page.input_value("#window") == "10"
    with page.expect_download() as download:
        page.click("#layout-save")
    saved = json.loads(Path(download.value.path()).read_text())
    assert saved["panels"][0] == "p_dps" and saved["window_s"] == 10
    saved["panels"][1] = "phi_deg"
    saved["scale"] = "fixed"
    good = tmp_path / "good.json"
    good.write_text(json.dumps(saved))
    page.set_input_files("#layout-load", str(good))
    page.wait_for_function(
        "() => document.querySelector(\".panel[data-index='1'] select.channel\").value === 'phi_deg'"
    )
    assert page.input_value("#scale") == "fixed"
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({**saved, "window_s": 7}))
    page.set_input_files("#layout-load", str(bad))
    page.wait_for_function(
        "() => document.getElementById('message').textContent.includes('layout not loaded')"
    )
    assert page.input_value(".panel[data-index='1'] select.channel") == "phi_deg"  # kept
    page.click("#layout-reset")
    assert (
        page.eval_on_selector_all(".panel select.channel", "els => els.map(e => e.value)")
        == DEFAULT_CHANNELS
    )


def test_screenshots_of_the_overplot_after_the_maneuvers(viewers: Viewers, running: Any) -> None:
    page = viewers.open(token=running.token)
    deadline = time.monotonic() + 20
    while running.feeder.script_t_s < 19.5 and time.monotonic() < deadline:  # past the rap
        time.sleep(0.1)
    page.wait_for_timeout(300)
    events = page.evaluate("overplot.store.events.map(e => e.kind)")
    assert "rate_saturation" in events
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / "display-overplot.png"))
    page.locator(".panel[data-index='4']").screenshot(path=str(ARTIFACTS / "panel-elevator.png"))


# The pen (js/ink.js) against the chart's own drawing: a panel of the page's modules, fed a
# made-up flight, charted whole, then given more samples that only the pen draws; the same
# samples charted whole by uPlot afterwards must darken the same pixels, each within two
# pixels of one the other darkened: uPlot rounds every vertex to the pixel grid (half a pixel
# either way, in x and in y; on this line, as steep as three pixels a pixel, that is up to two
# pixels) and the lines are antialiased; the pen's vertices are not rounded.
# A panel of the page's own modules (its palette and channel catalog as the page has them) in
# a box over the page, 700 x 300 px, for a made-up session of one channel, q_dps, predicted by
# ``sources``: ``await testPanel(sources)`` gives {panel, store, box}; ``painted()`` waits for
# the drawing to reach the canvas.
TEST_PANEL = """
  const { Panel } = await import('/static/js/panel.js');
  const { Store } = await import('/static/js/store.js');
  const { Palette } = await import('/static/js/palette.js');
  const { ChannelCatalog } = await import('/static/js/channels.js');
  const testPanel = async (sources) => {
    const palette = new Palette(document.documentElement);
    const catalog = new ChannelCatalog(await (await fetch('/api/channels')).json());
    const box = document.createElement('div');
    box.style.cssText = 'position: fixed; left: 0; top: 0; width: 700px; height: 300px; display: grid; background: #fff; z-index: 9';
    document.body.appendChild(box);
    const store = new Store();
    store.setSession({
      epoch: `test-${sources.join('-')}`, initialized: true, sources, trim: {},
      channels: [{ name: 'q_dps', title: 'q', unit: 'deg/s', predicted: sources, tolerance: null }],
    });
    const panel = new Panel(99, box, { palette, catalog, onChannel: () => {}, onFixed: () => {} });
    panel.configure(store, 'q_dps');
    return { panel, store, box };
  };
  const painted = () => new Promise((done) => requestAnimationFrame(() => setTimeout(done, 0)));
"""

# The pen (js/ink.js) against the chart's own drawing: a panel of the page's modules, fed a
# made-up flight, charted whole, then given more samples that only the pen draws; the same
# samples charted whole by uPlot afterwards must darken the same pixels, each within two
# pixels of one the other darkened: uPlot rounds every vertex to the pixel grid (half a pixel
# either way, in x and in y; on this line, as steep as three pixels a pixel, that is up to two
# pixels) and the lines are antialiased; the pen's vertices are not rounded.
PEN_VERSUS_CHART = (
    "async () => {"
    + TEST_PANEL
    + """
  const { panel, store, box } = await testPanel([]);
  const layout = { window_s: 20, scale: 'fixed', fixed: { q_dps: 10 } };
  const q = (t) => 8 * Math.sin(2 * t);  // a made-up pitch rate, deg/s
  const add = (k) => store.add({ t: k * 0.025, src: 0, m: 0, flight: [q(k * 0.025)], w: [null], pred: {} });
  for (let k = 0; k < 200; k++) add(k);   // 5 s: the window has room ahead (20 s)
  panel.update(layout);
  await painted();
  for (let k = 200; k < 240; k++) add(k);  // 1 s more, drawn by the pen alone
  panel.ink();
  const u = panel.plot;
  const r = u.pxRatio ?? window.devicePixelRatio ?? 1;
  // inside the pen's strip, clear of its ends (the first and last samples, 4.975 and 5.975 s)
  const [x0, x1] = [u.valToPos(5.1, 'x'), u.valToPos(5.9, 'x')];
  const height = u.bbox.height / r;
  // the dark pixels of a canvas whose top left corner is at (left, top) (CSS px of the plot
  // area) inside the plot area between x0 and x1, as [x, y] in CSS px of the plot area
  const dark = (canvas, left, top) => {
    const d = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height);
    const points = [];
    for (let py = 0; py < d.height; py++) {
      for (let px = 0; px < d.width; px++) {
        const i = 4 * (py * d.width + px);
        const x = (px + 0.5) / r + left;
        const y = (py + 0.5) / r + top;
        if (x >= x0 && x <= x1 && y >= 0 && y <= height && d.data[i + 3] > 100 && d.data[i] < 120) points.push([x, y]);
      }
    }
    return points;
  };
  const ink = panel.root.querySelector('canvas.ink');
  const byPen = dark(ink, parseFloat(ink.style.left), 0);
  panel.update(layout);  // now uPlot charts the same samples
  await painted();
  const chart = u.root.querySelector('.u-wrap > canvas');
  const byChart = dark(chart, -u.bbox.left / r, -u.bbox.top / r);
  const penCleared = !ink.getContext('2d').getImageData(0, 0, ink.width, ink.height).data.some((v, i) => i % 4 === 3 && v > 0);
  box.remove();
  return { byPen, byChart, penCleared, spanPx: x1 - x0 };
}"""
)


def farthest_px(points: list[list[float]], others: list[list[float]]) -> float:
    """The largest distance from a point of ``points`` to the nearest of ``others``, px."""
    return max(min(math.dist(p, o) for o in others) for p in points)


def test_the_pen_draws_new_samples_where_the_chart_puts_them(viewers: Viewers) -> None:
    page = viewers.open()
    result = page.evaluate(PEN_VERSUS_CHART)
    by_pen, by_chart = result["byPen"], result["byChart"]
    assert len(by_pen) > result["spanPx"] and len(by_chart) > result["spanPx"]
    assert farthest_px(by_pen, by_chart) <= 2.0
    assert farthest_px(by_chart, by_pen) <= 2.0
    assert result["penCleared"], "a whole redraw leaves the pen's strip blank"


# The palette on the page: each source's trace drawn level across the panel (flight at +5,
# linear at -5, nonlinear at 0 deg/s on a fixed +-10 scale, no tolerance band, no events),
# and the chart's opaque pixels counted by colour, inside the plot area.
LEVEL_TRACES = (
    "async () => {"
    + TEST_PANEL
    + """
  const { panel, store, box } = await testPanel(['linear', 'nonlinear']);
  for (let k = 0; k < 500; k++) {
    store.add({ t: k * 0.025, src: 0, m: 0, flight: [5], w: [null], pred: { linear: [-5], nonlinear: [0] } });
  }
  panel.update({ window_s: 20, scale: 'fixed', fixed: { q_dps: 10 } });
  await painted();
  const u = panel.plot;
  const chart = u.root.querySelector('.u-wrap > canvas');
  const { left, top, width, height } = u.bbox;
  const d = chart.getContext('2d').getImageData(left, top, width, height).data;
  const counts = {};
  const hex = (v) => v.toString(16).padStart(2, '0');
  for (let i = 0; i < d.length; i += 4) {
    if (d[i + 3] !== 255) continue;
    const colour = `#${hex(d[i])}${hex(d[i + 1])}${hex(d[i + 2])}`;
    counts[colour] = (counts[colour] ?? 0) + 1;
  }
  const spanPx = u.valToPos(store.newestTime(), 'x', true) - u.valToPos(0, 'x', true);
  box.remove();
  return { counts, spanPx };
}"""
)


def drawn_in(colour: str, pixel: str, *, coverage: float = 0.6, slack: int = 8) -> bool:
    """Whether ``pixel`` (``#rrggbb``) is ``colour`` laid on white at ``coverage`` or more:
    an antialiased one-pixel line covers a row of pixels only partly, each channel then
    is 255 - a (255 - c) for the one coverage a (to a few levels: the canvas rounds)."""
    c = [int(colour[i : i + 2], 16) for i in (1, 3, 5)]
    p = [int(pixel[i : i + 2], 16) for i in (1, 3, 5)]
    k = max(range(3), key=lambda i: 255 - c[i])  # the channel the colour darkens most
    a = (255 - p[k]) / (255 - c[k])
    return a >= coverage and all(abs(p[i] - (255 - a * (255 - c[i]))) <= slack for i in range(3))


def test_the_traces_are_drawn_in_the_palette_the_server_serves(viewers: Viewers) -> None:
    page = viewers.open()
    result = page.evaluate(LEVEL_TRACES)
    counts, span_px = result["counts"], result["spanPx"]
    assert span_px > 300, span_px
    # each solid trace darkens a row of pixels across its span in its own colour; the dashed
    # one, 6 pixels of every 9 less the dashes' blurred ends; no pixel passes for two colours
    for source, share in (("flight", 0.95), ("linear", 0.95), ("nonlinear", 0.5)):
        colour = palette.TRACES[source].colour
        drawn = sum(n for pixel, n in counts.items() if drawn_in(colour, pixel))
        assert share * span_px <= drawn <= 1.1 * span_px, (source, colour, drawn, counts)
    colours = [swatch.colour for swatch in palette.TRACES.values()]
    assert all(sum(drawn_in(c, pixel) for c in colours) <= 1 for pixel in counts)


# Names as channels.validate_name judges them: the page's rule (js/channels.js, from
# GET /api/channels) must agree on each.
NAMES = [
    "q_dps", "alpha_deg", "stick_pitch_in", "mach", "throttle", "t", "x_radps2", "qbar_psf",
    "Q_dps", "q_DPS", "q", "foo_bar", "alpha_deg_", "a__b_deg", "1a_deg", "_q_dps", "q-dps",
    "mach_deg", "vt_kt", "q dps",
]  # fmt: skip


def python_accepts(name: str) -> bool:
    try:
        validate_name(name)
    except ChannelNameError:
        return False
    return True


def test_the_page_checks_channel_names_by_the_servers_rule(viewers: Viewers) -> None:
    page = viewers.open()
    judged = page.evaluate(
        """async (names) => {
            const { ChannelCatalog } = await import('/static/js/channels.js');
            const catalog = new ChannelCatalog(await (await fetch('/api/channels')).json());
            return names.map((n) => catalog.isName(n));
        }""",
        NAMES,
    )
    assert judged == [python_accepts(n) for n in NAMES]
    assert any(judged) and not all(judged)


def test_a_restarted_source_shows_as_a_new_stream_and_one_initialize_recovers(
    viewers: Viewers, running: Any
) -> None:
    # Last in the file: the source's time starts again, as when its sender is restarted.
    page = viewers.open(token=running.token)
    page.wait_for_function("() => document.getElementById('role').textContent === 'Operator'")
    running.feeder.quiet()
    page.wait_for_timeout(1000)
    running.feeder.restart()
    page.wait_for_function("() => !document.getElementById('stream-note').hidden", timeout=5000)
    assert "NEW STREAM" in page.inner_text("#stream-note")
    assert page.locator("#init-banner").is_visible()
    assert "NOT INITIALIZED" in page.inner_text("#init-banner")
    assert running.status()["initialized"] is False
    page.wait_for_timeout(1000)  # a second of the new stream to take the trim from
    page.click("#initialize")
    page.wait_for_function(
        "() => !document.body.classList.contains('not-initialized')", timeout=3000
    )
    assert page.locator("#stream-note").is_hidden()
    page.wait_for_function(
        "() => overplot.store.pred.linear[overplot.store.channelIndex('q_dps')]"
        ".slice(-5).every((v) => v !== null)",
        timeout=3000,
    )
