"""``overplot identify`` on several maneuvers and recordings at once, estimated jointly."""

import json
import os
import subprocess
from pathlib import Path

import pytest

from demo_run import DemoRun
from overplot.analysis.airframe import flown_condition
from overplot.analysis.from_recording import flown_samples, maneuver_record, recording_cards
from overplot.analysis.identify import identify_card
from overplot.bank.bank import ModelBank
from overplot.record import read_recording
from overplot_command import overplot as run_overplot


def overplot(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "HOME": str(cwd), "XDG_CACHE_HOME": str(cwd / "cache")}
    return run_overplot(*args, cwd=cwd, env=env)


@pytest.fixture(scope="module")
def recording(demo_run: DemoRun) -> Path:
    """``overplot demo --headless`` (the session's one run): maneuvers 1 and 2 pitch, 3 the
    lateral x29-fig7."""
    return demo_run.recording


def identify_json(*args: str, cwd: Path) -> dict[str, object]:
    run = overplot("identify", *args, "--json", cwd=cwd)
    assert run.returncode == 0, run.stderr
    data: dict[str, object] = json.loads(run.stdout)
    return data


def test_all_is_every_maneuver_of_the_axis(recording: Path, tmp_path: Path) -> None:
    everything = identify_json(str(recording), "--maneuver", "all", cwd=tmp_path)
    listed = identify_json(str(recording), "--maneuver", "1,2", cwd=tmp_path)
    assert everything == listed and everything["records"] == ["maneuver 1", "maneuver 2"]
    lateral = identify_json(str(recording), "--axis", "lateral", "--maneuver", "all", cwd=tmp_path)
    assert lateral == identify_json(str(recording), "--maneuver", "3", cwd=tmp_path)


def test_several_recordings_are_the_records_passed_directly(
    recording: Path, tmp_path: Path
) -> None:
    run = overplot("identify", str(recording), str(recording), "--maneuver", "3", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    header = run.stdout.splitlines()[0]
    assert header == f"DEMO-TP1-600FPS-H10K, lateral axis, maneuvers 3 of {recording.name}; " \
        f"3 of {recording.name}:"  # fmt: skip
    joint = identify_json(str(recording), str(recording), "--maneuver", "3", cwd=tmp_path)
    rec = read_recording(recording)
    card = recording_cards(rec)["lateral"]
    record = maneuver_record(rec, 3, card)
    flown = flown_condition(card, flown_samples(rec, [3, 3]))  # as the command does
    direct = identify_card(card, [record, record], condition=flown).estimate
    parameters = joint["parameters"]
    assert isinstance(parameters, dict)
    assert {n: p["estimate"] for n, p in parameters.items()} == pytest.approx(direct.values)
    assert joint["frames"] == direct.frames == 2 * record.frames
    alone = identify_json(str(recording), "--maneuver", "3", cwd=tmp_path)["parameters"]
    assert isinstance(alone, dict)
    # The same maneuver twice holds twice the information: bounds sqrt(2) narrower.
    for name, p in parameters.items():
        assert p["cramer_rao"] == pytest.approx(alone[name]["cramer_rao"] / 2**0.5, rel=0.02)


def test_a_maneuver_out_of_range_is_one_line_naming_how_many(
    recording: Path, tmp_path: Path
) -> None:
    for spec in ("9", "3,9"):
        run = overplot("identify", str(recording), "--maneuver", spec, cwd=tmp_path)
        assert run.returncode == 1 and run.stdout == ""
        assert run.stderr.strip() == f"overplot: {recording}: no maneuver 9; it has 3"
    run = overplot("identify", str(recording), "--maneuver", "1,3", cwd=tmp_path)
    assert run.returncode == 1 and "different axes" in run.stderr
    assert len(run.stderr.strip().splitlines()) == 1


TP1 = "DEMO-TP1-600FPS-H10K"


@pytest.fixture(scope="module")
def flight_files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """``overplot sim --out`` files: x29-fig7 at two seeds, and a pitch 3-2-1-1."""
    out = tmp_path_factory.mktemp("flights")
    files = {}
    for name, script, seed in (("fig7-a", "x29-fig7", 1), ("fig7-b", "x29-fig7", 2),
                               ("pitch", "pitch-3211", 1)):  # fmt: skip
        path = out / f"{name}.csv"
        run = overplot("sim", "--script", script, "--fast", "--seed", str(seed),
                       "--out", str(path), cwd=out)  # fmt: skip
        assert run.returncode == 0, run.stderr
        files[name] = path
    return files


def test_json_is_one_object_with_the_estimates_and_the_check(
    flight_files: dict[str, Path], demo_bank: ModelBank, tmp_path: Path
) -> None:
    bank = ("--models", str(demo_bank.folder), "--testpoint", TP1)
    alone = identify_json(str(flight_files["fig7-a"]), *bank, cwd=tmp_path)
    assert alone["converged"] is True and alone["check"] is None and alone["start"] == "card"
    estimates = alone["estimates"]
    assert isinstance(estimates, dict) and set(estimates) == set(alone["parameters"])
    for name, entry in estimates.items():
        assert set(entry) == {"value", "initial", "bound_2sigma"}, name
    checked = identify_json(str(flight_files["fig7-a"]), *bank,
                            "--check", str(flight_files["fig7-b"]), cwd=tmp_path)  # fmt: skip
    check = checked["check"]
    assert isinstance(check, dict)
    assert len(check["maneuvers"]) == 1 and check["maneuvers"][0]["name"].startswith("fig7-b.csv")
    # The identified model predicts the other flight of the same aircraft (the demo card's
    # wrong derivatives put right): Theil's U far below the 0.1 the issue asks.
    for channel in ("beta_deg", "p_dps", "r_dps"):
        assert check["channels"][channel]["tic"] < 0.1, channel
        assert check["channels"][channel]["rms"] > 0.0
    assert checked["estimates"] == estimates  # the check changes nothing of the estimates


def test_the_check_is_printed_after_the_estimates(
    flight_files: dict[str, Path], demo_bank: ModelBank, tmp_path: Path
) -> None:
    run = overplot("identify", str(flight_files["fig7-a"]), "--models", str(demo_bank.folder),
                   "--testpoint", TP1, "--check", str(flight_files["fig7-b"]), cwd=tmp_path)  # fmt: skip
    assert run.returncode == 0, run.stderr
    text = run.stdout
    assert text.index("Output-error estimates") < text.index("derivatives the flight says")
    assert text.index("derivatives the flight says") < text.index("Check:")
    assert "fig7-b.csv" in text.split("Check:")[1]


def test_the_short_period_from_a_flight_file(
    flight_files: dict[str, Path], demo_bank: ModelBank, tmp_path: Path
) -> None:
    # The demo's pitch card is stick-driven and has no deliberate errors: its airframe is
    # the aircraft's linearization, so the estimates stay near the card's; M_q excepted,
    # whose best linear value for a maneuver moves with its amplitude (docs/identification.md).
    data = identify_json(str(flight_files["pitch"]), "--axis", "longitudinal",
                         "--models", str(demo_bank.folder), "--testpoint", TP1, cwd=tmp_path)  # fmt: skip
    assert data["converged"] is True and data["stabilized"] is True
    assert data["outputs"] == ["alpha_deg", "q_dps"]
    estimates = data["estimates"]
    assert isinstance(estimates, dict)
    assert set(estimates) == {"Z_alpha", "M_alpha", "M_q", "M_de"}
    for name in ("Z_alpha", "M_alpha", "M_de"):
        entry = estimates[name]
        assert entry["value"] == pytest.approx(entry["initial"], rel=0.06), name
    assert data["moved"] in ([], ["M_q"])


def test_the_markers_inside_the_maneuvers_identified_are_in_the_json(
    recording: Path, tmp_path: Path
) -> None:
    import shutil

    from overplot.record import MarkerEntry
    from overplot.record.log import entry_json

    marked = tmp_path / "marked"
    shutil.copytree(recording, marked)
    first = read_recording(marked).maneuver(1)
    inside = MarkerEntry(t=(first.t_start + first.t_end) / 2, text="in maneuver 1")
    after = MarkerEntry(t=first.t_end + 0.5 * (read_recording(marked).maneuver(2).t_start
                                               - first.t_end), text="between")  # fmt: skip
    with (marked / "log.jsonl").open("a", encoding="utf-8") as log:
        for marker in (inside, after):
            log.write(json.dumps(entry_json(marker)) + "\n")
    data = identify_json(str(marked), "--maneuver", "1", cwd=tmp_path)
    assert data["markers"] == [
        {"recording": str(marked), "maneuver": 1, "t_s": inside.t, "text": inside.text}
    ]
