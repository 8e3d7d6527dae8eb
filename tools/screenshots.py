"""The pictures of docs/display.md, taken from the live demo with headless chromium.

    python tools/screenshots.py [--out docs] [--only NAME ...]

Starts ``overplot demo`` on a free loopback port (its tokens from the environment), waits
for what each picture shows, and writes it into ``--out``:

- ``display-screenshot.png``: the whole page after maneuver 1 (fig6's doublets and rap);
- ``cursors.png``: one panel with cursors A and B set through the page's API;
- ``quicklook-picture.png``: the quick look of maneuver 1 (tables, s-plane, bars);
- ``display-derived-limits.png``: ``nz_g - 1`` added as a panel, the elevator's limits;
- ``markers.png``: an engineer's page with a marker dropped;
- ``history-replay.png``: maneuver 1 reopened beside the live view while maneuver 2 runs.

``quicklook-page.png`` (the hard copy's quick-look page) is made by tests/report from its
test record, not here. Every wait is bounded; the demo is stopped at the end.
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import subprocess
import sys
import tempfile
import time
import urllib.parse
import urllib.request
from collections.abc import Callable
from pathlib import Path
from typing import Any

from playwright.sync_api import Page, sync_playwright

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run"]
VIEWPORT = {"width": 1600, "height": 1000}
OPERATOR = "screenshots-operator"
ENGINEER = "screenshots-engineer"
PICTURES = (
    "display-screenshot",
    "cursors",
    "quicklook-picture",
    "display-derived-limits",
    "markers",
    "history-replay",
)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def until(condition: Callable[[], object], timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            if condition():
                return
        except OSError:
            pass
        time.sleep(0.25)
    raise SystemExit(f"screenshots: {what} not within {timeout_s:g} s")


def get(url: str) -> Any:
    with urllib.request.urlopen(url, timeout=5) as answer:
        return json.loads(answer.read())


def post(url: str, payload: dict[str, Any], token: str) -> Any:
    request = urllib.request.Request(
        url,
        data=json.dumps(payload).encode(),
        method="POST",
        headers={"Content-Type": "application/json", "X-Operator-Token": token},
    )
    with urllib.request.urlopen(request, timeout=5) as answer:
        return json.loads(answer.read() or b"null")


def open_page(browser: Any, url: str, token: str | None = None) -> Page:
    page: Page = browser.new_page(viewport=VIEWPORT)
    # ?probe: the page's counters and store on ``window.overplot`` (js/bench_probe.js)
    query = urllib.parse.urlencode({"probe": "", **({"token": token} if token else {})})
    page.goto(f"{url}?{query}")
    page.wait_for_function("() => window.overplot && overplot.stats.frames > 5")
    return page


def take(out: Path, only: set[str]) -> list[Path]:
    port = free_port()
    url = f"http://127.0.0.1:{port}/"
    env = {**os.environ, "OVERPLOT_OPERATOR_TOKEN": OPERATOR, "OVERPLOT_ENGINEER_TOKEN": ENGINEER}
    written: list[Path] = []
    with tempfile.TemporaryDirectory() as folder:
        demo = subprocess.Popen(
            [sys.executable, "-m", "overplot.cli", "demo", "--port", str(port), "--out", folder],
            env=env,
            stdout=subprocess.DEVNULL,
        )
        try:
            until(lambda: get(url + "api/status"), 60, "the demo's page")

            def maneuver() -> dict[str, Any]:
                return dict(get(url + "api/status")["maneuver"])

            with sync_playwright() as pw:
                browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
                engineer = open_page(browser, url, ENGINEER)
                page = open_page(browser, url, OPERATOR)

                def shot(name: str, target: Any) -> None:
                    if name in only:
                        path = out / f"{name}.png"
                        target.screenshot(path=str(path))
                        written.append(path)

                # fig6's doublets then its rap: maneuver 1, its quick look once printed
                until(lambda: maneuver()["state"] == "active", 60, "maneuver 1")
                page.wait_for_timeout(8000)
                engineer.fill("#marker-text", "buffet onset")
                engineer.click("#marker-form button[type=submit]")
                page.wait_for_timeout(6000)
                shot("markers", engineer)
                engineer.close()  # one drawing page is enough for the niced printer
                until(lambda: maneuver()["number"] >= 2, 120, "the end of maneuver 1")
                page.wait_for_selector("#quicklook-verdicts tr[data-channel]", timeout=240_000)
                page.evaluate(
                    """() => { const t = overplot.store.t;
                               overplot.cursors.set('A', t[Math.floor(t.length * 0.3)]);
                               overplot.cursors.set('B', t[Math.floor(t.length * 0.6)]); }"""
                )
                page.wait_for_timeout(1000)
                page.evaluate("() => window.scrollTo(0, 0)")
                shot("display-screenshot", page)
                shot("cursors", page.locator('.panel[data-index="0"]'))
                shot("quicklook-picture", page.locator("#quicklook-box"))
                page.click("#cursors-clear")

                # maneuver 1 reopened while maneuver 2 runs
                until(lambda: maneuver()["state"] == "active", 120, "maneuver 2")
                row = page.locator('#maneuver-list li[data-number="1"] .maneuver-open')
                row.wait_for(timeout=60_000)
                row.click()
                page.wait_for_function("() => overplot.replay.store.t.length > 100")
                page.wait_for_timeout(3000)
                shot("history-replay", page.locator(".views"))
                page.click("#replay-close")

                # a derived panel and the card's limits on the elevator's panels
                post(url + "api/derived", {"name": "nz_minus_1_g", "expression": "nz_g - 1"},
                     OPERATOR)  # fmt: skip
                page.select_option(".panel[data-index='7'] select.channel", "nz_minus_1_g")
                page.select_option(".panel[data-index='5'] select.channel", "elevator_dps")
                page.wait_for_timeout(4000)
                page.evaluate("() => window.scrollTo(0, 0)")
                shot("display-derived-limits", page)
                browser.close()
        finally:
            demo.terminate()
            try:
                demo.wait(timeout=20)
            except subprocess.TimeoutExpired:
                demo.kill()
    return written


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("docs"))
    parser.add_argument("--only", nargs="*", choices=PICTURES, default=list(PICTURES))
    options = parser.parse_args()
    for path in take(options.out, set(options.only)):
        print(path)


if __name__ == "__main__":
    main()
