"""Derived channels and the card's limits on the page, in a real browser (Debian's chromium,
Playwright): the operator adds ``nz_g - 1`` as a panel, whose values are nz_g - 1 of the
frames received; the elevator's panel and its rate's show dashed lines at the card's limits
(in the chart's scale), and a panel's head says what its tolerance band is."""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from overplot.bank.bank import ModelBank

ARTIFACTS = Path(__file__).parent / "artifacts"  # screenshots for a person to look at
TESTPOINT = "DEMO-TP1-600FPS-H10K"

PANEL = """(i) => { const p = overplot.panels[i]; const y = p.plot.scales.y;
    return { channel: p.channel, limits: p.limits, lo: y.min, hi: y.max,
             head: p.root.querySelector('.trim').textContent }; }"""


@pytest.fixture(scope="module")
def running(start_display: Callable[..., Any]) -> Iterator[Any]:
    with start_display() as server:
        yield server


def columns(page: Any, *names: str) -> list[list[float | None]]:
    """The store's last 200 samples of the channels ``names``, read at one moment."""
    return list(
        page.evaluate(
            "(ns) => ns.map((n) => overplot.store.flight[overplot.store.channelIndex(n)].slice(-200))",
            list(names),
        )
    )


def test_a_derived_panel_and_the_limit_lines(
    open_page: Callable[..., Any], running: Any, bank: ModelBank
) -> None:
    cards = bank.cards(TESTPOINT).values()
    limits = {s: lim for card in cards for s, lim in card.limits.items()}
    tolerances = {c: tol for card in cards for c, tol in card.tolerances.items()}
    errors: list[str] = []
    with open_page(running.url, errors, token=running.token) as page:
        page.wait_for_selector("#derived-form", state="visible")
        # a wrong one is refused with the server's line, and nothing changes
        page.fill("#derived-name", "x_dps")
        page.fill("#derived-expression", "nz_g - 1")
        page.click("#derived-form button")
        page.wait_for_function(
            "() => document.getElementById('message').textContent.includes('states its unit')"
        )
        page.fill("#derived-name", "nz_minus_1_g")
        page.click("#derived-form button")  # onto panel 8, the form's default
        page.wait_for_function(
            """() => overplot.panels[7].channel === 'nz_minus_1_g'
                && overplot.store.t.length > 40"""
        )
        assert page.evaluate("() => overplot.layout().derived") == [
            {"name": "nz_minus_1_g", "expression": "nz_g - 1"}
        ]
        assert not page.evaluate("() => overplot.store.session.initialized")
        nz, derived = columns(page, "nz_g", "nz_minus_1_g")
        assert len(nz) > 40
        for a, d in zip(nz, derived, strict=True):
            assert a is not None and d == pytest.approx(a - 1.0, abs=2e-5)

        running.initialize_when_quiet()
        page.wait_for_function(
            "() => overplot.store.session.initialized && overplot.store.t.length > 20"
        )
        trim = page.evaluate("() => overplot.store.session.trim")
        elevator = limits["elevator_deg"]
        page.wait_for_function(f"() => ({PANEL})(4).limits && ({PANEL})(4).limits.length === 2")
        shown = page.evaluate(PANEL, 4)
        assert shown["channel"] == "elevator_deg"
        values = sorted(line["value"] for line in shown["limits"])
        assert values == pytest.approx(
            [elevator.min - trim["elevator_deg"], elevator.max - trim["elevator_deg"]], abs=1e-4
        )
        assert shown["lo"] <= values[0] and shown["hi"] >= values[1]  # in the chart's scale
        # the surface-rate panel kind: the elevator's rate, its lines at the card's rate limit
        page.select_option(".panel[data-index='5'] select.channel", "elevator_dps")
        page.wait_for_function(
            f"() => ({PANEL})(5).channel === 'elevator_dps' && ({PANEL})(5).limits.length === 2"
        )
        rate = page.evaluate(PANEL, 5)
        assert elevator.rate_dps is not None
        assert sorted(line["value"] for line in rate["limits"]) == pytest.approx(
            [-elevator.rate_dps, elevator.rate_dps]
        )
        assert rate["lo"] <= -elevator.rate_dps and rate["hi"] >= elevator.rate_dps
        # the tolerance band's meaning, in the pitch rate's panel head
        q = tolerances["q_dps"]
        head = page.evaluate(PANEL, 0)["head"]
        said = re.search(r"tolerance: ±([\d.]+) deg/s(?: or ([\d.]+) %)?", head)
        assert said is not None, head
        assert float(said[1]) == pytest.approx(q.abs)
        assert (float(said[2]) / 100 if said[2] else 0.0) == pytest.approx(q.rel or 0.0), head
        # after initialize the derived channel is a perturbation from its trim, as nz_g is
        nz, derived = columns(page, "nz_g", "nz_minus_1_g")
        pairs = [(a, d) for a, d in zip(nz, derived, strict=True) if a is not None]
        assert len(pairs) > 10
        for a, d in pairs:
            assert d == pytest.approx(a, abs=3e-5)
        ARTIFACTS.mkdir(exist_ok=True)
        page.wait_for_timeout(1500)
        page.screenshot(path=str(ARTIFACTS / "derived-limits.png"))
        assert errors == []
