"""The demanded-against-delivered event where an engineer reads it: `overplot sim` of the
x29-fig6 rap, then `overplot replay` with its metrics JSON and its hard copy (read back with
pdftotext), and the page's wire message."""

import json
import re
import subprocess
from pathlib import Path
from typing import Any

import pytest

from overplot.compare.detectors import Event
from overplot.server.messages import events as events_message
from overplot_command import overplot

CARD = """
[[testpoint]]
name = "TP-DEMO"
aircraft = "demo"
vt_fps = 600
alt_ft = 10000
drive = "stick"
"""
DEMAND = re.compile(r"elevator: the linear model demanded (\d+) deg/s, the actuator gave (\d+)")


@pytest.fixture(scope="module")
def replayed(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    folder = tmp_path_factory.mktemp("demanded")
    run = overplot("sim", "--script", "x29-fig6", "--out", "run.csv", "--fast", cwd=folder)
    assert run.returncode == 0, run.stderr
    (folder / "cards.toml").write_text(CARD)
    built = overplot("models", "build", "cards.toml", "--out", "bank", cwd=folder)
    assert built.returncode == 0, built.stderr
    run = overplot("replay", "run.csv", "--models", "bank", "--testpoint", "TP-DEMO",
                   "--metrics-json", "m.json", "--report", "r.pdf", cwd=folder)  # fmt: skip
    assert run.returncode == 0, run.stderr
    return folder, json.loads((folder / "m.json").read_text())


def test_the_metrics_json_carries_the_demand_with_both_numbers(replayed) -> None:
    folder, metrics = replayed
    truth = json.loads((folder / "run.truth.json").read_text())
    demands = [e for e in metrics["events"] if e["kind"] == "demanded_rate"]
    saturations = [e for e in metrics["events"] if e["kind"] == "rate_saturation"]
    assert demands and all(e["channel"] == "elevator_deg" for e in demands)
    rate_truth = [s for s in truth["limits"] if s["kind"] == "rate"]
    for demand in demands:
        match = DEMAND.fullmatch(demand["detail"])
        assert match, demand["detail"]
        asked, gave = (int(g) for g in match.groups())
        assert asked > 60 and abs(gave - 60) <= 1  # the demo's elevator: 60 deg/s
        assert any((s["t_start"], s["t_end"]) == (demand["t_start"], demand["t_end"])
                   for s in saturations)  # fmt: skip
        # on the limit where the simulator had the elevator on it
        assert any(s["t_start"] - 0.03 <= demand["t_start"] <= s["t_end"] for s in rate_truth)
    # and in the rap's maneuver
    rap = next(m for m in metrics["maneuvers"] if m["t_start"] == pytest.approx(18.0))
    assert rap["t_start"] <= demands[0]["t_start"] <= rap["t_end"]


def test_the_hard_copy_lists_the_demand(replayed) -> None:
    folder, metrics = replayed
    text = subprocess.run(["pdftotext", "-layout", str(folder / "r.pdf"), "-"],
                          capture_output=True, text=True, check=True).stdout  # fmt: skip
    flat = " ".join(text.split())
    demands = [e for e in metrics["events"] if e["kind"] == "demanded_rate"]
    assert demands
    for demand in demands:
        assert "demanded_rate" in flat
        assert demand["detail"] in flat, demand["detail"]


def test_the_page_s_events_message_carries_the_demand_s_words() -> None:
    detail = "elevator: the linear model demanded 96 deg/s, the actuator gave 60"
    sent = json.loads(
        events_message([Event("demanded_rate", "elevator_deg", 18.275, 18.5, detail)])
    )
    assert sent["events"] == [{"kind": "demanded_rate", "channel": "elevator_deg",
                               "t_start": 18.275, "t_end": 18.5, "detail": detail}]  # fmt: skip
