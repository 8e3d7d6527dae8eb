"""The two cursors, continuous scroll and the quick look as a table and a picture, in a real
browser (Debian's chromium, Playwright), on the fig6 doublets flown over UDP: the delta time
is the difference of the two times set (by the page's own cursors and by clicks at the pixels
of two times, the quick look open), continuous scroll keeps the newest sample at the right
edge, and the quick look's tables and s-plane hold what the server's ``quicklook`` message
says."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from playwright.sync_api import Page

ARTIFACTS = Path(__file__).parent / "artifacts"  # screenshots for a person to look at
MIN_PLOT_PX = 60  # a chart's plotting area, CSS px: room to read a trace and click on it


@pytest.fixture(scope="module")
def running(start_display: Callable[..., Any]) -> Iterator[Any]:
    with start_display() as server:
        yield server


def delta_text(page: Page, index: int) -> str:
    return str(page.inner_text(f'.panel[data-index="{index}"] .cursor-readout .delta-t'))


def test_cursors_scroll_and_the_quick_look(
    open_page: Callable[..., Any], running: Any, wait: Callable[..., None]
) -> None:
    errors: list[str] = []
    with open_page(running.url, errors, token=running.token) as page:
        try:
            running.fly_doublets()
            page.wait_for_function("() => overplot.store.t.length > 120")

            # Two cursors by the page's own API: every panel's delta time is B - A.
            t_a, t_b = page.evaluate(
                "() => { const t = overplot.store.t; return [t[20], t[t.length - 10]]; }"
            )
            page.evaluate(
                f"() => {{ overplot.cursors.set('A', {t_a}); overplot.cursors.set('B', {t_b}); }}"
            )
            page.wait_for_selector('.panel[data-index="7"] .cursor-readout .delta-t')
            for index in range(8):
                assert delta_text(page, index) == f"Δt {t_b - t_a:.3f} s"

            # Continuous scroll: at every whole redraw the window ends at the newest sample; paging
            # leaves room at its head.
            ends = "() => overplot.panels.map((p) => p.xRange[1] - p.inkedUntil)"
            wait(lambda: max(page.evaluate(ends)) > 0.5, timeout_s=5, what="paging's head room")
            page.select_option("#scroll", "continuous")
            assert page.evaluate("() => overplot.layout().scroll") == "continuous"
            page.wait_for_timeout(500)
            for _ in range(5):
                gaps = page.evaluate(
                    """() => overplot.panels.map((p) => [p.xRange[1] - p.inkedUntil,
                                                        overplot.store.newestTime() - p.xRange[1]])"""
                )
                for head, behind in gaps:
                    assert head == pytest.approx(0.0, abs=1e-9)
                    # Frames that came since the last drawing (a shared machine's page lags): under
                    # paging's head room.
                    assert -1e-9 <= behind < 0.5  # to the float rounding of the subtraction
                page.wait_for_timeout(100)
            stored = page.evaluate("() => JSON.parse(localStorage.getItem('overplot.layout'))")
            assert stored["scroll"] == "continuous"  # saved with the layout

            # The quick look of the doublets: its tables are the message's data.
            wait(lambda: running.feeder.script_t_s >= 16.0, timeout_s=30, what="the doublets")
            running.feeder.quiet()
            # The printer runs niced: on a loaded machine it waits for idle time.
            page.wait_for_function("() => overplot.stats.lastQuicklook !== null", timeout=180_000)
            message = page.evaluate("() => overplot.stats.lastQuicklook")
            rows = page.evaluate(
                """() => [...document.querySelectorAll('#quicklook-verdicts tr[data-channel]')]
                         .map((r) => [...r.cells].map((c) => c.textContent))"""
            )
            assert len(rows) == len(message["verdicts"]) > 0
            for row, v in zip(rows, message["verdicts"], strict=True):
                u = "" if v["tic"] is None else f"{v['tic']:.3f}"
                assert row[:3] + row[4:] == [
                    v["channel"],
                    v["verdict"],
                    u,
                    "yes" if v["excited"] else "no",
                ]
                assert float(row[3]) == pytest.approx(v["noise_rms"], rel=0.05)  # 2 digits shown
            badges = page.evaluate(
                "() => [...document.querySelectorAll('#quicklook-verdicts .verdict-badge')]"
                ".map((b) => b.className)"
            )
            assert len(badges) == len(message["verdicts"])
            modes = page.evaluate(
                """() => [...document.querySelectorAll('#quicklook-modes tr')].slice(1)
                         .map((r) => [...r.cells].map((c) => c.textContent))"""
            )
            assert [m[0] for m in modes] == [m["source"] for m in message["modes"]]
            for row, m in zip(modes, message["modes"], strict=True):
                assert float(row[1]) == pytest.approx(m["wn_radps"], abs=5e-4)
                assert float(row[3]) == pytest.approx(m["zeta"], abs=5e-4)
                assert float(row[2]) == pytest.approx(m["wn_sigma_radps"], abs=5e-4)
            poles = page.evaluate(
                "() => [...document.querySelectorAll('#quicklook-splane .ql-pole')]"
                ".map((g) => g.dataset.source)"
            )
            assert poles == [m["source"] for m in message["modes"]]
            assert message["identification"]["identified"] is False  # a pitch maneuver
            assert "not identified" in page.inner_text("#quicklook-identification")
            page.locator("#quicklook-box").screenshot(path=str(ARTIFACTS / "quicklook-picture.png"))

            # With the quick look open every chart keeps a plotting area (the page scrolls rather
            # than squeeze them): a chart of no height had its clicks taken for drags.
            heights = page.evaluate(
                "() => overplot.panels.map((p) => p.plot.bbox.height / (p.plot.pxRatio ?? 1))"
            )
            assert min(heights) >= MIN_PLOT_PX, heights

            # By the mouse: a click at the pixel of a known time sets A, a shift-click at another B
            # (the source paused, so that the window does not roll between reading and clicking).
            running.feeder.pause()
            page.wait_for_timeout(600)  # every chart redrawn whole since the last frame
            plot = page.locator('.panel[data-index="0"] .u-over')
            plot.scroll_into_view_if_needed()
            box = plot.bounding_box()
            assert box is not None
            known, pixel_s = page.evaluate(
                """() => { const u = overplot.panels[0].plot, [x0, x1] = overplot.panels[0].xRange;
                           const times = [x0 + 0.3 * (x1 - x0), x0 + 0.7 * (x1 - x0)];
                           return [times.map((t) => [t, u.valToPos(t, 'x')]),
                                   u.posToVal(1, 'x') - u.posToVal(0, 'x')]; }"""
            )
            (at_a, x_a), (at_b, x_b) = known
            page.mouse.click(box["x"] + x_a, box["y"] + box["height"] / 2)
            page.keyboard.down("Shift")
            page.mouse.click(box["x"] + x_b, box["y"] + box["height"] / 2)
            page.keyboard.up("Shift")
            a, b = page.evaluate("() => [overplot.cursors.t.A, overplot.cursors.t.B]")
            # a click lands on a whole pixel
            assert (a, b) == pytest.approx((at_a, at_b), abs=pixel_s)
            running.feeder.resume()
            page.wait_for_function(
                "(want) => document.querySelector('.panel[data-index=\"3\"] .cursor-readout .delta-t')"
                "?.textContent === want",
                arg=f"Δt {b - a:.3f} s",
            )
            ARTIFACTS.mkdir(exist_ok=True)
            page.locator('.panel[data-index="0"]').screenshot(path=str(ARTIFACTS / "cursors.png"))
        finally:
            running.feeder.resume()
    assert errors == []
