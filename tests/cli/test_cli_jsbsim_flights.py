"""JSBSim's F-16 flown by its own flight-control system (examples/jsbsim-f16), then replayed as a
user would: ``overplot models build`` on the example card, the generator's three flights
(``overplot sim --aircraft jsbsim:f16 --vt 600 --alt 15000 --inputs ...``), ``overplot replay
--metrics-json`` on each; the detectors' events held to the truth no one tuned them to."""

from __future__ import annotations

import csv
import importlib.util
import json
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

from overplot_command import overplot
from truth_events import saturation_found_within_one_sample, unmatched_limits

FOLDER = Path(__file__).parents[2] / "examples" / "jsbsim-f16"
STEP_S = 1.0 / 120.0  # JSBSim's f16 integrates at 120 Hz (its own dt, three steps a frame)


@pytest.fixture(scope="module")
def generator() -> ModuleType:
    spec = importlib.util.spec_from_file_location("make_flights", FOLDER / "make_flights.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def bank(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("bank")
    built = overplot("models", "build", str(FOLDER / "cards.toml"), "--out", str(out))
    assert built.returncode == 0, built.stderr
    return out


@pytest.fixture(scope="module")
def flights(
    generator: ModuleType, bank: Path, tmp_path_factory: pytest.TempPathFactory
) -> dict[str, dict[str, Any]]:
    """Each flight: its telemetry, its truth, and its replay's metrics."""
    out = tmp_path_factory.mktemp("flights")
    made: dict[str, dict[str, Any]] = {}
    for name in generator.FLIGHTS:
        telemetry = generator.make(name, out)
        metrics = out / f"{name}.metrics.json"
        replay = overplot("replay", str(telemetry), "--models", str(bank),
                          "--testpoint", generator.TESTPOINT, "--metrics-json", str(metrics))  # fmt: skip
        assert replay.returncode == 0, replay.stderr
        with telemetry.open() as file:
            rows = sum(1 for _ in csv.reader(file)) - 1
        made[name] = {
            "rows": rows,
            "truth": json.loads(telemetry.with_suffix(".truth.json").read_text()),
            "metrics": json.loads(metrics.read_text()),
        }
    return made


def test_models_build_builds_the_jsbsim_f16_card(bank: Path, generator: ModuleType) -> None:
    index = json.loads((bank / "index.json").read_text())
    cards = {(c["testpoint"], c["axis"]): c for c in index["cards"]}
    assert set(cards) == {(generator.TESTPOINT, a) for a in ("longitudinal", "lateral")}
    for card in cards.values():
        assert card["aircraft"] == "jsbsim:f16"
        assert card["condition"]["vt_fps"] == pytest.approx(600.0)
        assert card["condition"]["alt_ft"] == 15000.0
    longitudinal = json.loads(
        (bank / cards[generator.TESTPOINT, "longitudinal"]["file"]).read_text()
    )
    assert longitudinal["dt_s"] == 0.025
    assert longitudinal["limits"]["elevator_deg"]["rate_dps"] == 166.54


def test_the_rap_puts_the_elevator_on_its_rate_limit_twice(
    flights: dict[str, dict[str, Any]], generator: ModuleType
) -> None:
    # The flight: two bursts at the rate limit, 75 and 92 ms (9 and 11 JSBSim steps),
    # the first from the rap's start; no travel limit, no other surface.
    limits = flights["rap"]["truth"]["limits"]
    assert [(s["surface"], s["kind"]) for s in limits] == [("elevator_deg", "rate")] * 2
    steps = [round((s["t_end"] - s["t_start"]) / STEP_S) for s in limits]
    assert steps == [9, 11]
    rap = generator.FLIGHTS["rap"].inputs[0]
    assert limits[0]["t_start"] == pytest.approx(rap.start_s, abs=1e-9)
    assert limits[1]["t_start"] < rap.end_s + 0.05  # the FCS's rebound as the stick returns


@pytest.mark.parametrize("name", ["pitch-doublets", "lateral"])
def test_the_small_maneuvers_reach_no_limit(flights: dict[str, dict[str, Any]], name: str) -> None:
    assert flights[name]["truth"]["limits"] == []
    assert set(flights[name]["truth"]["actuator_limits"]) == {
        "elevator_deg", "aileron_deg", "rudder_deg",
    }  # fmt: skip


@pytest.mark.parametrize("name", ["rap", "pitch-doublets", "lateral"])
def test_replay_reads_every_frame_and_finds_each_maneuver(
    flights: dict[str, dict[str, Any]], generator: ModuleType, name: str
) -> None:
    metrics = flights[name]["metrics"]
    assert metrics["input"]["frames_read"] == flights[name]["rows"]
    starts = [m["t_start"] for m in metrics["maneuvers"]]
    for pilot_input in generator.FLIGHTS[name].inputs:
        assert any(abs(t - pilot_input.start_s) <= generator.DT_S for t in starts), starts


@pytest.mark.parametrize("name", ["rap", "pitch-doublets", "lateral"])
def test_no_limit_event_where_the_truth_has_none(
    flights: dict[str, dict[str, Any]], generator: ModuleType, name: str
) -> None:
    events, truth = flights[name]["metrics"]["events"], flights[name]["truth"]["limits"]
    assert unmatched_limits(events, truth, generator.DT_S, kind="position") == ([], [])
    if name != "rap":
        assert unmatched_limits(events, truth, generator.DT_S, kind="rate") == ([], [])


def test_the_raps_short_rate_saturations_are_found_within_one_sample(
    flights: dict[str, dict[str, Any]], generator: ModuleType
) -> None:
    # The 5-sample smoothed rate of the display missed these 3-sample bursts; the bursts are
    # found from the position differences themselves (compare/saturation.py).
    metrics, truth = flights["rap"]["metrics"], flights["rap"]["truth"]
    assert saturation_found_within_one_sample(metrics["events"], truth["limits"], generator.DT_S)


@pytest.mark.parametrize("name", ["rap", "pitch-doublets"])
def test_a_pitch_maneuver_leaves_the_lateral_channels_not_excited(
    flights: dict[str, dict[str, Any]], name: str
) -> None:
    """JSBSim's FCS holds the wings level through a pitch input: roll and yaw rate, bank and
    side force stay within their noise, and their verdict says so instead of a Theil's U of
    noise against noise; the pitch channels the maneuver moves are judged (issue 16)."""
    for maneuver in flights[name]["metrics"]["maneuvers"]:
        linear = maneuver["sources"]["linear"]
        for channel in ("p_dps", "r_dps", "phi_deg", "ny_g"):
            assert linear[channel]["verdict"] == "not excited", (maneuver["number"], channel)
            assert linear[channel]["tic"] is None
        for channel in ("alpha_deg", "q_dps"):
            assert linear[channel]["excited"], (maneuver["number"], channel)
            assert linear[channel]["verdict"] in ("agrees", "disagrees")
