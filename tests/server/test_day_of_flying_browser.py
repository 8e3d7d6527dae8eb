"""Issue 19's "Done when", as a user meets it in the live demo: ``overplot demo`` in a
subprocess of its own, two pages (an engineer's and a watcher's) in Debian's chromium. The
engineer drops a marker during maneuver 1 (the watcher's page has it within 1 s; the next
hard copy, maneuver 1's, has its text: pdftotext), adds ``nz_g - 1`` as a panel from the
page (its values nz_g - 1 of the frames, to the page's decimals), sees the elevator's travel
limits on its panel at the card's values, and reopens maneuver 2 while maneuver 4 runs.

The details each step rests on (a watcher refused, the badges, the limits' scale, the rate
panel) are the other browser tests' (test_history_markers_browser, test_derived_browser);
this one checks they hold together in the demo, as one user's afternoon.
And the x29like's demo: its default layout shows its own surfaces, never an empty panel.
"""

from __future__ import annotations

import json
import re
import subprocess
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest

from overplot.channels import SURFACES
from overplot.lti.card import ModelCard
from processes import Process, free_port, get, status, until

ARTIFACTS = Path(__file__).parent / "artifacts"  # screenshots for a person to look at
OPERATOR = "day-of-flying-operator"
ENGINEER = "day-of-flying-engineer"
TEXT = "buffet onset"
G_DECIMALS = 3  # js/format.js formatValue: a load factor to the thousandth
REOPENED, RUNNING = 2, 4  # the demo flies its fourth maneuver some 45 s after it starts


@contextmanager
def demo(folder: Path, *args: str) -> Iterator[str]:
    """``overplot demo`` on a free port, its files in ``folder``: the page's address."""
    port = free_port()
    process = Process(
        ["demo", "--port", str(port), "--out", str(folder), *args],
        folder / "demo.log",
        env={"OVERPLOT_OPERATOR_TOKEN": OPERATOR, "OVERPLOT_ENGINEER_TOKEN": ENGINEER},
    )
    url = f"http://127.0.0.1:{port}/"
    try:
        until(lambda: get(url, "api/status")[0] == 200, timeout_s=60, say="the demo's page")
        yield url
    finally:
        process.stop()


def maneuvers(url: str) -> list[dict[str, Any]]:
    return list(get(url, "api/maneuvers")[1]["maneuvers"])


def test_a_day_of_flying_in_the_live_demo(
    open_page: Callable[..., Any], demo_cards: dict[str, ModelCard], tmp_path: Path
) -> None:
    elevator = {s: lim for c in demo_cards.values() for s, lim in c.limits.items()}["elevator_deg"]
    errors: list[str] = []
    with demo(tmp_path) as url:
        with (
            open_page(url, errors, token=ENGINEER) as engineer,
            open_page(url, errors) as watcher,
        ):
            until(
                lambda: status(url)["maneuver"]["state"] == "active", timeout_s=60, say="maneuver 1"
            )

            # a marker, on the other page within 1 s
            engineer.fill("#marker-text", TEXT)
            engineer.click("#marker-form button[type=submit]")
            watcher.wait_for_function(
                "(text) => overplot.store.markers.some((m) => m.text === text)",
                arg=TEXT,
                timeout=1000,
            )

            # nz_g - 1 as a panel, from the engineer's page
            engineer.wait_for_selector("#derived-form", state="visible", timeout=2000)
            engineer.fill("#derived-name", "nz_minus_1_g")
            engineer.fill("#derived-expression", "nz_g - 1")
            engineer.click("#derived-form button")  # onto panel 8, the form's default
            engineer.wait_for_function(
                """() => overplot.panels[7].channel === 'nz_minus_1_g'
                    && overplot.store.t.length > 40 && overplot.store.session.initialized"""
            )
            nz, derived, trim = engineer.evaluate(
                """() => { const s = overplot.store, k = (n) => s.flight[s.channelIndex(n)].slice(-40);
                           return [k('nz_g'), k('nz_minus_1_g'), s.session.trim]; }"""
            )
            for a, d in zip(nz, derived, strict=True):  # absolute: the trim added back
                assert d + trim["nz_minus_1_g"] == pytest.approx(
                    a + trim["nz_g"] - 1.0, abs=0.5 * 10**-G_DECIMALS
                )
            watcher.wait_for_function(  # computed on the server, for every viewer
                "() => overplot.store.channelIndex('nz_minus_1_g') >= 0", timeout=2000
            )

            # the elevator's travel limits, labelled at the card's values
            engineer.wait_for_function("() => overplot.panels[4].limits.length === 2")
            assert engineer.evaluate("() => overplot.panels[4].channel") == "elevator_deg"
            labels = engineer.evaluate("() => overplot.panels[4].limits.map((l) => l.label)")
            said = {
                m[1]: float(m[2])
                for m in (re.match(r"(max|min) (\S+) deg", x) for x in labels)
                if m
            }
            assert said == pytest.approx({"max": elevator.max, "min": elevator.min}, abs=0.05)
            watcher.close()  # one page drawing at 40 Hz is enough for the niced printer

            # maneuver 2 reopened while maneuver 4 runs
            running = until(lambda: (m := status(url)["maneuver"])["number"] >= RUNNING
                            and m["state"] == "active" and m["number"],
                            timeout_s=90, say=f"maneuver {RUNNING}")  # fmt: skip
            row = next(r for r in maneuvers(url) if r["number"] == REOPENED)
            engineer.click(
                f'#maneuver-list li[data-number="{REOPENED}"] .maneuver-open', timeout=5000
            )
            engineer.wait_for_function("() => overplot.replay.store.t.length > 100", timeout=5000)
            shown = engineer.evaluate(
                "() => [overplot.replay.store.t[0], overplot.replay.store.t.at(-1), overplot.stats.frames]"
            )
            assert shown[0] <= row["t_start_s"] and shown[1] == pytest.approx(
                row["t_end_s"], abs=0.05
            )
            engineer.wait_for_function("(n) => overplot.stats.frames > n + 40", arg=shown[2])
            assert status(url)["maneuver"]["number"] == running  # the live one goes on
            ARTIFACTS.mkdir(exist_ok=True)
            engineer.screenshot(path=str(ARTIFACTS / "day-of-flying.png"))

        # maneuver 1's hard copy, the marker's text in it (the pages closed: the niced
        # printer's turn)
        until(lambda: (rows := maneuvers(url)) and rows[0]["report"], timeout_s=120,
              say="maneuver 1's hard copy")  # fmt: skip
        pdf = tmp_path / "reports" / maneuvers(url)[0]["report"].removeprefix("/reports/")
        text = subprocess.run(["pdftotext", "-layout", str(pdf), "-"], capture_output=True,
                              text=True, check=True).stdout  # fmt: skip
        assert TEXT in text

    assert errors == []


SURFACE_PANEL = 4  # the default layout's: the demo's elevator (layout.js DEFAULT_CHANNELS)
SHOWN = """() => overplot.panels.map((p) => { const s = overplot.store, k = s.channelIndex(p.channel);
    return [p.channel, k < 0 ? 0 : s.flight[k].filter((v) => v !== null).length]; })"""


def test_the_x29like_demo_shows_its_own_surfaces(
    open_page: Callable[..., Any], tmp_path: Path
) -> None:
    """The x29like has canard, flaperon and strake, no elevator: the default layout's surface
    panel shows one it has, also in a layout whose other channels leave an unused one first."""
    layout = tmp_path / "layout.json"
    errors: list[str] = []
    with demo(tmp_path, "--aircraft", "x29like") as url, open_page(url, errors) as page:
        session = page.evaluate("() => overplot.store.session.channels.map((c) => c.name)")
        surfaces = [c for c in session if c in SURFACES]
        assert "canard_deg" in surfaces and "elevator_deg" not in session
        page.wait_for_function("() => overplot.store.t.length > 40")
        shown = page.evaluate(SHOWN)
        assert shown[SURFACE_PANEL][0] == "canard_deg"
        for channel, samples in shown:  # no panel without data, surfaces or others
            assert channel in session and samples > 40, shown
        # a layout of the demo's, phi in theta's place: theta is unused, the surface panel
        # still shows a surface
        panels = page.evaluate(
            "async () => (await import('/static/js/layout.js')).DEFAULT_CHANNELS"
        )
        panels[panels.index("theta_deg")] = "phi_deg"
        layout.write_text(json.dumps({"version": 1, "panels": panels, "window_s": 20,
                                      "scale": "auto"}))  # fmt: skip
        page.set_input_files("#layout-load", str(layout))
        page.wait_for_function("() => overplot.panels[3].channel === 'phi_deg'")
        assert page.evaluate(SHOWN)[SURFACE_PANEL][0] in surfaces
    assert errors == []
