"""The maneuver history and the engineers' markers in a real browser (Debian's chromium,
Playwright): two pages, one with the engineer's token drops a marker and the other shows it
within a second; a viewer without the token is refused; the next hard copy has the marker
(its text read with pdftotext); the history's rows carry the badges /api/maneuvers gives,
and maneuver 1 opened while maneuver 2 runs is drawn while the live frames still arrive."""

from __future__ import annotations

import subprocess
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

ARTIFACTS = Path(__file__).parent / "artifacts"  # screenshots for a person to look at
ENGINEER = "engineer-secret-2"
TEXT = "buffet onset"


@pytest.fixture(scope="module")
def running(
    start_display: Callable[..., Any], tmp_path_factory: pytest.TempPathFactory
) -> Iterator[Any]:
    record_dir = tmp_path_factory.mktemp("recordings")
    with start_display(record_dir=record_dir, engineer_token=ENGINEER) as server:
        yield server


def maneuvers(running: Any) -> list[dict[str, Any]]:
    return list(running.get("/api/maneuvers")[1]["maneuvers"])


def test_markers_reach_every_page_and_a_maneuver_reopens_beside_the_live_view(
    open_page: Callable[..., Any], running: Any, wait: Callable[..., None]
) -> None:
    errors: list[str] = []
    with (
        open_page(running.url, errors, token=ENGINEER) as engineer,
        open_page(running.url, errors) as viewer,
    ):
        engineer.wait_for_selector("#marker-form", state="visible")
        assert viewer.locator("#marker-form").is_hidden()  # a viewer has no form
        assert engineer.inner_text("#role") == "Engineer"

        running.fly_doublets()
        wait(lambda: running.status()["maneuver"]["state"] == "active", timeout_s=10.0,
             what="maneuver 1")  # fmt: skip
        engineer.fill("#marker-text", TEXT)
        engineer.click("#marker-form button[type=submit]")
        viewer.wait_for_function(
            "(text) => overplot.store.markers.some((m) => m.text === text)", arg=TEXT, timeout=1000
        )
        refused = viewer.evaluate(
            """async () => (await fetch('/api/marker', {method: 'POST',
                headers: {'Content-Type': 'application/json'},
                body: JSON.stringify({text: 'not mine'})})).status"""
        )
        assert refused == 403
        ARTIFACTS.mkdir(exist_ok=True)
        engineer.screenshot(path=str(ARTIFACTS / "markers-engineer.png"))
        engineer.close()  # one page drawing at 40 Hz is enough for the niced printer to starve

        wait(lambda: running.feeder.script_t_s >= 16.0, timeout_s=30, what="the doublets")
        assert running.post("/api/halt", {}, token=running.token)[0] == 200  # maneuver 1 ends
        running.feeder.quiet()
        wait(lambda: maneuvers(running) and maneuvers(running)[0]["report"], timeout_s=240.0,
             what=f"maneuver 1's hard copy ({running.status()['maneuver']})")  # fmt: skip
        first = maneuvers(running)[0]
        pdf = running.report_dir / first["report"].removeprefix("/reports/")
        text = subprocess.run(["pdftotext", "-layout", str(pdf), "-"], capture_output=True,
                              text=True, check=True).stdout  # fmt: skip
        assert TEXT in text

        wait(lambda: running.status()["maneuver"]["state"] == "armed", timeout_s=20.0,
             what="armed again")  # fmt: skip
        running.feeder.release()
        wait(lambda: running.status()["maneuver"]["number"] == 2
             and running.status()["maneuver"]["state"] == "active", timeout_s=30.0,
             what=f"maneuver 2 ({running.status()['maneuver']})")  # fmt: skip
        row = viewer.locator('#maneuver-list li[data-number="1"]')
        row.wait_for(timeout=5000)
        badges = row.evaluate(
            "(li) => Object.fromEntries([...li.querySelectorAll('.verdict-badge')]"
            ".map((b) => [b.dataset.channel, b.dataset.verdict]))"
        )
        assert badges == {v["channel"]: v["verdict"] or "none" for v in first["verdicts"]}
        assert "agrees" in badges.values()
        row.locator(".maneuver-open").click()
        viewer.wait_for_selector("#replay", state="visible")
        viewer.wait_for_function("() => overplot.replay.store.t.length > 100")
        frames_before = viewer.evaluate("() => overplot.stats.frames")
        drawn = viewer.evaluate(
            "() => overplot.replay.panels.map((p) => p.plot ? p.plot.data[0].length : 0)"
        )
        assert min(drawn) > 100  # every panel drew the recorded maneuver
        ts = viewer.evaluate("() => [overplot.replay.store.t[0], overplot.replay.store.t.at(-1)]")
        assert ts[0] <= first["t_start_s"] and ts[1] == pytest.approx(first["t_end_s"], abs=0.05)
        viewer.wait_for_function("(n) => overplot.stats.frames > n + 40", arg=frames_before)
        assert running.status()["maneuver"]["number"] == 2  # still flying the next one
        viewer.screenshot(path=str(ARTIFACTS / "history-replay.png"))
    assert errors == []
