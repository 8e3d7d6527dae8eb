"""The page's stream selector (issue 17 point 3) in Debian's chromium, headless: a display
server of two engines' streams (``serve --bus URL --stream alpha --stream bravo``, each engine
fed by its own ``overplot sim``, tests/bus_helpers.py) shows the selector; choosing ``bravo``
puts it in the address and reconnects the charts to bravo's stream (its session, frames the
bravo engine published, the panels drawn); a link with ``?stream=bravo`` opens bravo. A
server of one stream (here the embedded one) shows no selector.
"""

from __future__ import annotations

import contextlib
import json
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import pytest
from playwright.sync_api import Browser, Page

from bus_helpers import OTHER_TESTPOINT, TESTPOINT, published, two_streams, until
from overplot.bank.bank import ModelBank

WAIT_MS = 20_000
MIN_DARK_PIXELS = 100  # a panel that drew its axes, grid and a trace has hundreds


@pytest.fixture(scope="module")
def running(bank: ModelBank, tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, Any]]:
    with two_streams(bank, tmp_path_factory.mktemp("streams-browser")) as running:
        yield running


@contextlib.contextmanager
def opened(browser: Browser, probe: Any, url: str, **params: str) -> Iterator[Page]:
    page = browser.new_page(viewport={"width": 1400, "height": 900})
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    try:
        probe.goto(page, url, **params)
        page.wait_for_function("() => window.overplot && overplot.stats.frames > 10",
                               timeout=WAIT_MS)  # fmt: skip
        yield page
    finally:
        page.close()
    assert errors == []


def session_testpoint(page: Page) -> str | None:
    return page.evaluate("() => overplot.store.session && overplot.store.session.testpoint")


def newest_frame_of(page: Page, url: str, stream: str) -> bool:
    """The page's newest frame is one the engine of ``stream`` published (and no other)."""
    frame = page.evaluate("() => overplot.stats.lastFrame")
    with ThreadPoolExecutor(1) as reader:  # Playwright's loop runs in this thread
        held = reader.submit(published, url, stream).result(timeout=30)
    sent = [json.loads(data) for kind, data in held if kind in ("frames", "paired")]
    return bool(frame in sent)


def test_the_selector_switches_the_charts_to_the_stream_chosen(
    running: dict[str, Any], browser: Browser, probe: Any
) -> None:
    url = running["url"]
    with opened(browser, probe, running["two"]) as page:
        assert page.is_visible("#stream-choice")
        options = page.eval_on_selector_all("#stream option", "(os) => os.map((o) => o.value)")
        assert options == ["alpha", "bravo"] and page.input_value("#stream") == "alpha"
        assert session_testpoint(page) == TESTPOINT
        assert newest_frame_of(page, url, "alpha") and not newest_frame_of(page, url, "bravo")
        page.select_option("#stream", "bravo")
        page.wait_for_function(f"() => overplot.store.session?.testpoint === {OTHER_TESTPOINT!r}",
                               timeout=WAIT_MS)  # fmt: skip
        assert page.url.endswith("stream=bravo")
        frames = page.evaluate("() => overplot.stats.frames")
        page.wait_for_function(f"() => overplot.stats.frames > {frames + 20}", timeout=WAIT_MS)
        assert newest_frame_of(page, url, "bravo") and not newest_frame_of(page, url, "alpha")
        until(lambda: min(probe.dark_pixels(page)) > MIN_DARK_PIXELS, timeout_s=10,
              say="every panel drew bravo's traces")  # fmt: skip
        assert page.input_value("#stream") == "bravo"
    with opened(browser, probe, running["two"], stream="bravo") as page:  # a link to bravo
        assert page.input_value("#stream") == "bravo"
        assert session_testpoint(page) == OTHER_TESTPOINT


def test_a_server_of_one_stream_shows_no_selector(
    start_display: Any, browser: Browser, probe: Any
) -> None:
    with start_display() as server, opened(browser, probe, server.url) as page:
        page.wait_for_timeout(500)  # the page has read GET /api/streams
        assert page.evaluate("() => document.getElementById('stream-choice').hidden") is True
