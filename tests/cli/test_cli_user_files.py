"""A user's flight file, as a ground station writes it (its own names, its clock's jitter),
through ``overplot identify`` and ``overplot report FILE``."""

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from foreign_names import read_columns as _columns
from foreign_names import rename
from foreign_names import write_columns as _write
from overplot_command import overplot

CARD = """
[[testpoint]]
name = "TP-DEMO"
aircraft = "demo"
vt_fps = 600
alt_ft = 10000
drive = "stick"
"""


@pytest.fixture(scope="module")
def fig7(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The x29-fig7 flight (run.csv), its bank, and the same flight under the ground
    station's names (foreign.csv: every channel upper-cased with a prefix, time in ms) with
    its map (foreign.toml)."""
    folder = tmp_path_factory.mktemp("fig7")
    run = overplot("sim", "--script", "x29-fig7", "--out", "run.csv", "--fast", cwd=folder)
    assert run.returncode == 0, run.stderr
    (folder / "cards.toml").write_text(CARD)
    assert overplot("models", "build", "cards.toml", "--out", "bank", cwd=folder).returncode == 0
    rename(folder / "run.csv", folder / "foreign.csv", folder / "foreign.toml")
    return folder


def test_identify_takes_a_jittery_file(fig7: Path) -> None:
    """The demo's own flight, its clock jittering by up to 2 % (seeded): the records are
    resampled onto the 25 ms grid and the fit runs, where uniform sampling was refused."""
    header, data = _columns(fig7 / "run.csv")
    period_s = float(np.median(np.diff(data[:, 0])))
    rng = np.random.default_rng(15)
    data[:, 0] += period_s * rng.uniform(-0.01, 0.01, data.shape[0])
    _write(fig7 / "jitter.csv", header, data)
    common = ("--models", "bank", "--testpoint", "TP-DEMO", "--axis", "lateral", "--json")
    run = overplot("identify", "jitter.csv", *common, cwd=fig7)
    assert run.returncode == 0, run.stderr
    estimate = json.loads(run.stdout)
    assert estimate["frames"] > 100 and estimate["parameters"]
    data[:, 0] += period_s * rng.uniform(-0.06, 0.06, data.shape[0])  # now up to 14 %
    _write(fig7 / "rough.csv", header, data)
    run = overplot("identify", "rough.csv", *common, cwd=fig7)
    assert run.returncode == 1 and len(run.stderr.strip().splitlines()) == 1
    assert "uniformly spaced" in run.stderr


def test_report_of_a_flight_file_under_foreign_names(fig7: Path) -> None:
    """``report FILE --map``: the file run through the engine, every maneuver printed; the
    same maneuvers as the replay of our own file finds."""
    common = ("--models", "bank", "--testpoint", "TP-DEMO")
    run = overplot(
        "report", "foreign.csv", "--map", "foreign.toml", *common, "--out", "f.pdf", cwd=fig7
    )
    assert run.returncode == 0, run.stderr
    replayed = overplot("replay", "run.csv", *common, "--metrics-json", "m.json", cwd=fig7)
    assert replayed.returncode == 0, replayed.stderr
    maneuvers = json.loads((fig7 / "m.json").read_text())["maneuvers"]
    assert maneuvers and f"hard copy of {len(maneuvers)} maneuvers -> f.pdf" in run.stdout
    text = subprocess.run(
        ["pdftotext", "-layout", str(fig7 / "f.pdf"), "-"], capture_output=True, text=True,
        check=True,
    ).stdout  # fmt: skip
    for m in maneuvers:  # each maneuver's summary, at the replay's times
        assert f"maneuver {m['number']}, {m['t_start']:.2f}" in text
    unmapped = overplot("report", "foreign.csv", *common, "--out", "g.pdf", cwd=fig7)
    assert unmapped.returncode == 1 and len(unmapped.stderr.strip().splitlines()) == 1
    assert "no time parameter 't' (s)" in unmapped.stderr and not (fig7 / "g.pdf").exists()
    bare = overplot("report", "foreign.csv", "--out", "g.pdf", cwd=fig7)
    assert bare.returncode == 1 and "needs --models DIR and --testpoint NAME" in bare.stderr


def test_sim_inputs_flies_the_recorded_controls_again(tmp_path: Path) -> None:
    """x29-fig7 flown without noise, its telemetry renamed by a map, flown again from that
    file's pilot controls: the same controls, and the same responses (the same aircraft, the
    same frames: to one float32 step of the channel's largest value, the telemetry's
    resolution, where a difference of 1e-16 in a control rounds a value the other way)."""
    flown = overplot("sim", "--script", "x29-fig7", "--no-noise", "--out", "a.csv", "--fast",
                     cwd=tmp_path)  # fmt: skip
    assert flown.returncode == 0, flown.stderr
    rename(tmp_path / "a.csv", tmp_path / "f.csv", tmp_path / "f.toml")
    header, data = _columns(tmp_path / "a.csv")
    again = overplot("sim", "--inputs", "f.csv", "--map", "f.toml", "--no-noise", "--out",
                     "b.csv", "--fast", cwd=tmp_path)  # fmt: skip
    assert again.returncode == 0, again.stderr
    assert again.stdout.startswith("inputs:f.csv: 480 frames, 12 s")
    header_b, replayed = _columns(tmp_path / "b.csv")
    assert header_b == header and replayed.shape == data.shape
    assert np.allclose(replayed[:, 0], data[:, 0], rtol=0, atol=1e-12)
    float32_step = np.spacing(np.max(np.abs(data), axis=0).astype(np.float32))
    for j, channel in enumerate(header[1:], start=1):
        assert np.max(np.abs(replayed[:, j] - data[:, j])) <= float32_step[j], channel
