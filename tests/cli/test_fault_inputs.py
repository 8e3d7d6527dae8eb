"""Bad input to the real `overplot` process: one line on stderr, a non-zero exit, nothing
half-written (issue 14, items 8 to 10); and a Chapter 10 file with packets time-reversed or
duplicated, counted in the summary and the metrics JSON, refused when mostly unusable."""

from __future__ import annotations

import csv
import json
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from overplot.telemetry.ch10_packet import TYPE_PCM1, read_packets
from overplot_command import overplot

CARD = """[[testpoint]]
name = "TP"
aircraft = "demo"
vt_fps = 600
alt_ft = 10000
drive = "stick"
"""


@pytest.fixture(scope="module")
def flown(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder with a flight (run.csv, run.ch10: the simulator's, by the project's writers),
    its model bank (bank/) and cards.toml."""
    folder = tmp_path_factory.mktemp("flown")
    for suffix in (".csv", ".ch10"):
        run = overplot("sim", "--script", "x29-fig6", "--out", f"run{suffix}", "--fast", cwd=folder)
        assert run.returncode == 0, run.stderr
    (folder / "cards.toml").write_text(CARD)
    build = overplot("models", "build", "cards.toml", "--out", "bank", cwd=folder)
    assert build.returncode == 0, build.stderr
    return folder


def _one_line_failure(run: subprocess.CompletedProcess[str]) -> None:
    assert run.returncode != 0, run.stdout
    assert "Traceback" not in run.stderr + run.stdout, run.stderr
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("overplot: "), run.stderr


def _edited_ch10(source: Path, target: Path, edit: str) -> None:
    """The recording with its PCM packets edited: ``duplicate`` sends 20 of them twice;
    ``reverse`` sends them all in reverse order (time and setup packets stay in place)."""
    with open(source, "rb") as stream:
        packets = [(p.header.data_type, p.raw) for _, p in read_packets(stream)]
    pcm = [i for i, (kind, _) in enumerate(packets) if kind == TYPE_PCM1]
    out = [raw for _, raw in packets]
    if edit == "duplicate":
        for i in reversed(pcm[10:30]):
            out.insert(i + 1, packets[i][1])
    else:
        for i, j in zip(pcm, reversed(pcm), strict=True):
            out[i] = packets[j][1]
    target.write_bytes(b"".join(out))


def test_duplicated_ch10_packets_are_counted_in_the_summary_and_the_metrics(flown: Path) -> None:
    _edited_ch10(flown / "run.ch10", flown / "dup.ch10", "duplicate")
    run = overplot(
        "replay", "dup.ch10", "--models", "bank", "--testpoint", "TP",
        "--metrics-json", "dup.json", cwd=flown,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    frames_per_packet = 4  # the writer's at 40 Hz: 10 packets a second
    rejected = 20 * frames_per_packet
    assert f"input: {880 + rejected} frames read, rejected: time_not_increasing {rejected}" in (
        run.stdout
    )
    metrics = json.loads((flown / "dup.json").read_text())
    assert metrics["input"] == {
        "frames_read": 880 + rejected,
        "rejected": {"time_not_increasing": rejected},
    }
    assert metrics["frames"] > 800  # the rest of the flight compared as before


def test_a_mostly_time_reversed_ch10_file_is_refused_in_one_line(flown: Path) -> None:
    _edited_ch10(flown / "run.ch10", flown / "rev.ch10", "reverse")
    run = overplot(
        "replay", "rev.ch10", "--models", "bank", "--testpoint", "TP",
        "--metrics-json", "rev.json", "--record", "rev-recording", cwd=flown,
    )  # fmt: skip
    _one_line_failure(run)
    assert not (flown / "rev-recording").exists()  # refused before anything was written
    # Most frames step back and are dropped; a few runs of a packet far enough behind start a
    # short new stream each (telemetry/continuity.py), as a live source's would.
    found = re.search(r"880 frames read, (\d+) rejected \(time_not_increasing \1", run.stderr)
    assert found and int(found.group(1)) > 440, run.stderr
    assert not (flown / "rev.json").exists()


def _csv_variant(flown: Path, name: str, edit: str) -> str:
    with (flown / "run.csv").open(newline="") as text:
        rows = list(csv.reader(text))
    header = rows[0]
    if edit == "huge":
        rows[300][header.index("q_dps")] = "1e155"
        rows[301][header.index("alpha_deg")] = "-1.7e308"
    elif edit == "alpha_rad":
        header[header.index("alpha_deg")] = "alpha_rad"
    elif edit == "empty":
        rows = rows[:1]
    with (flown / name).open("w", newline="") as out:
        csv.writer(out).writerows(rows)
    return name


TRIM = ("trim", "f16")
F16_502 = ("trim", "f16", "--alt", "10000", "--vt", "502")
LINEARIZE = ("linearize", "f16", "--alt", "10000", "--vt", "502")
FAILING = [
    (*TRIM, "--alt", "10000", "--vt", "-502"),
    (*TRIM, "--alt", "10000", "--vt", "nan"),
    (*TRIM, "--alt", "10000", "--vt", "inf"),
    (*TRIM, "--alt", "nan", "--vt", "502"),
    (*TRIM, "--alt", "200000", "--vt", "502"),
    (*TRIM, "--alt", "-100000", "--vt", "502"),
    (*F16_502, "--turn-rate", "nan"),
    (*F16_502, "--pull-up", "1e308"),
    (*F16_502, "--mach", "0.5"),
    (*LINEARIZE, "--states", "vt_fps,bogus_rad"),
    (*LINEARIZE, "--outputs", "alpha_deg,bogus_deg"),
    (*LINEARIZE, "--inputs", "bogus"),
    ("serve", "--port", "-1"),
    ("serve", "--udp", "70000"),
    ("serve", "--ch10-udp", "-5"),
    ("sim", "--aircraft", "f16", "--out", "x.csv", "--fast"),
]


@pytest.mark.parametrize("args", FAILING, ids=" ".join)
def test_bad_command_lines_fail_in_one_line(tmp_path: Path, args: tuple[str, ...]) -> None:
    _one_line_failure(overplot(*args, cwd=tmp_path))
    assert not list(tmp_path.iterdir())  # nothing written


@pytest.mark.parametrize(
    "extra",
    ["alt_ft = 200000", "alt_ft = -100000", "pull_up_radps = 1e308", "xcg = nan"],
)
def test_bad_cards_fail_in_one_line_naming_the_card(tmp_path: Path, extra: str) -> None:
    field = extra.split(" = ")[0]
    card = "\n".join(line for line in CARD.splitlines() if not line.startswith(field))
    (tmp_path / "cards.toml").write_text(card + "\n" + extra + "\n")
    run = overplot("models", "build", "cards.toml", "--out", "bank", cwd=tmp_path)
    _one_line_failure(run)
    assert "cards.toml testpoint 'TP'" in run.stderr and field in run.stderr
    assert not (tmp_path / "bank").exists()


def test_a_card_file_not_utf8_fails_in_one_line(tmp_path: Path) -> None:
    (tmp_path / "cards.toml").write_bytes(b"\xff\xfe" + CARD.encode())
    run = overplot("models", "build", "cards.toml", "--out", "bank", cwd=tmp_path)
    _one_line_failure(run)
    assert "not UTF-8" in run.stderr and not (tmp_path / "bank").exists()


@pytest.mark.parametrize(
    ("edit", "options", "said"),
    [
        ("alpha_rad", (), "no channel alpha_deg"),
        ("empty", (), "no frames in the file"),
        ("none", ("--init-at", "nan"), "--init-at"),
        ("none", ("--speed", "nan"), "--speed"),
        ("none", ("--speed", "-1"), "--speed"),
    ],
)
def test_bad_replays_fail_in_one_line_and_write_nothing(
    flown: Path, edit: str, options: tuple[str, ...], said: str
) -> None:
    name = _csv_variant(flown, f"{edit}.csv", edit) if edit != "none" else "run.csv"
    out = f"{edit}-{len(options)}.json"
    run = overplot(
        "replay", name, "--models", "bank", "--testpoint", "TP", "--metrics-json", out, *options,
        cwd=flown,
    )  # fmt: skip
    _one_line_failure(run)
    assert said in run.stderr and not (flown / out).exists()


def test_a_huge_cell_is_scored_not_a_traceback(flown: Path) -> None:
    """1e155 and -1.7e308 in the flight, one cell each: isolated, they are spikes, left out
    of the figures (which stay finite) and counted."""
    name = _csv_variant(flown, "huge.csv", "huge")
    run = overplot(
        "replay", name, "--models", "bank", "--testpoint", "TP", "--metrics-json", "huge.json",
        cwd=flown,
    )  # fmt: skip
    assert run.returncode == 0 and "Traceback" not in run.stderr, run.stderr
    channels = json.loads((flown / "huge.json").read_text())["channels"]
    for channel in ("q_dps", "alpha_deg"):
        figures = channels[channel]
        assert figures["spikes_excluded"] >= 1 and np.isfinite(figures["rms"])
        assert figures["max_abs"] < 1e3


def test_an_unstable_model_is_reported_as_outside_tolerance(flown: Path) -> None:
    """A card whose A matrix grows without bound: its prediction overflows to no number,
    and the channels it predicts are reported outside tolerance, never 'agrees'."""
    bank = flown / "unstable"
    bank.mkdir(exist_ok=True)
    for path in (flown / "bank").iterdir():
        data = json.loads(path.read_text())
        if path.name.endswith(".longitudinal.json"):
            data["A"] = (np.array(data["A"]) * 1e200).tolist()
        (bank / path.name).write_text(json.dumps(data))
    run = overplot(
        "replay", "run.csv", "--models", "unstable", "--testpoint", "TP",
        "--metrics-json", "unstable.json", cwd=flown,
    )  # fmt: skip
    assert run.returncode == 0 and "Traceback" not in run.stderr, run.stderr
    metrics = json.loads((flown / "unstable.json").read_text())
    for maneuver in metrics["maneuvers"]:
        assert maneuver["sources"]["linear"]["q_dps"]["within_tolerance"] is False
    assert not re.search(r"\bagrees\b", run.stdout.split("maneuver 1")[-1])  # "disagrees"
