"""The page's quick look shows each channel's verdict, in a real browser (Debian's chromium,
Playwright): the fig6 doublets flown over UDP, the maneuver ended, its quick look printed;
the pitch channels agree, the lateral ones are not excited and show no U, as the printer's
message says (the server sends what the page shows)."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

ARTIFACTS = Path(__file__).parent / "artifacts"  # screenshots for a person to look at


@pytest.fixture(scope="module")
def running(start_display: Callable[..., Any]) -> Iterator[Any]:
    with start_display() as server:
        yield server


def test_the_quick_look_shows_each_channels_verdict(
    open_page: Callable[..., Any], running: Any, wait: Callable[..., None]
) -> None:
    errors: list[str] = []
    with open_page(running.url, errors, token=running.token) as page:
        running.fly_doublets()
        # Trimmed again before the rap (18 s): the maneuver ends 3 s after the doublets, and
        # its quick look is the only one printed (a rap in progress would be printed at the
        # server's stop).
        wait(lambda: running.feeder.script_t_s >= 16.0, timeout_s=30, what="the doublets")
        running.feeder.quiet()
        page.wait_for_selector("#quicklook-verdicts tr[data-channel]", timeout=60_000)
        rows = page.evaluate(
            """() => Object.fromEntries([...document.querySelectorAll(
                '#quicklook-verdicts tr[data-channel]')].map((r) => [r.dataset.channel,
                { verdict: r.cells[1].textContent, u: r.cells[2].textContent,
                  cls: r.cells[1].className }]))"""
        )
        for channel in ("alpha_deg", "q_dps", "nz_g"):
            assert rows[channel]["verdict"] == "agrees", rows
            assert float(rows[channel]["u"]) < 0.2 and rows[channel]["cls"] == "verdict-agrees"
        for channel in ("beta_deg", "p_dps", "r_dps"):
            assert rows[channel] == {
                "verdict": "not excited", "u": "", "cls": "verdict-not-excited"
            }, rows  # fmt: skip
        assert "Maneuver 1" in page.inner_text("#quicklook-title")
        ARTIFACTS.mkdir(exist_ok=True)
        page.locator("#quicklook-box").screenshot(path=str(ARTIFACTS / "quicklook-verdicts.png"))
    assert errors == []
