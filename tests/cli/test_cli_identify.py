"""``overplot identify`` on several maneuvers and recordings at once, estimated jointly."""

import json
import os
import subprocess
from pathlib import Path

import pytest

from overplot.analysis.from_recording import maneuver_record, recording_cards
from overplot.analysis.identify import identify_card
from overplot.record import read_recording
from overplot_command import overplot as run_overplot


def overplot(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "HOME": str(cwd), "XDG_CACHE_HOME": str(cwd / "cache")}
    return run_overplot(*args, cwd=cwd, env=env)


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``overplot demo --headless``: maneuvers 1 and 2 pitch, 3 the lateral x29-fig7."""
    out = tmp_path_factory.mktemp("demo")
    run = overplot("demo", "--headless", "--duration", "36", "--out", str(out), cwd=out)
    assert run.returncode == 0, run.stderr
    (folder,) = [p.parent for p in out.glob("*/log.jsonl")]
    return folder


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
    direct = identify_card(card, [record, record]).estimate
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
