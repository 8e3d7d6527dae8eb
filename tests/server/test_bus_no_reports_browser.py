"""``--no-reports`` on the page (issue 17): the list of hard copies of a server that prints
none says so, in Debian's chromium; one that prints says none is there yet."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from playwright.sync_api import Browser

PAGE_WAIT_MS = 10_000


def test_the_page_says_the_server_prints_no_hard_copies(
    start_display: Callable[..., Any], browser: Browser
) -> None:
    for hard_copies, said in ((False, "prints no hard copies"), (True, "none yet")):
        with start_display(hard_copies=hard_copies) as running:
            page = browser.new_page()
            try:
                page.goto(running.url)
                page.locator("#reports", has_text=said).wait_for(timeout=PAGE_WAIT_MS)
            finally:
                page.close()
