"""Benchmark of identification from flight files: 4 maneuvers in 2 files, in seconds.

The files are written as a ground station would: each holds two of the simulator's x29-fig7
maneuvers (the demo aircraft, at two seeds each) with a 30 s gap in its time between them,
in CSV with overplot's channel names. ``overplot identify A.csv B.csv --maneuver all`` finds
the 4 maneuvers and estimates the lateral derivatives jointly, from the demo card's wrong
model. The baselines, measured in the same run: the flight time of the data (the ratio says
how many times faster than the flight the answer comes), and the identification from one
maneuver. Run: ``make bench``. Target (issue 15): under 10 s.
"""

from __future__ import annotations

import csv
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from importlib import resources
from pathlib import Path

from overplot.analysis.airframe import AXES
from overplot.analysis.identify import identify_card
from overplot.analysis.records import Record, record_from_table
from overplot.analysis.validation import check_model
from overplot.analysis.windows import maneuver_windows
from overplot.bank.bank import ModelBank
from overplot.bank.build import build_bank
from overplot.bank.testpoints import parse_cards
from overplot.sim.pilot import script
from overplot.sim.run import Flight, fly
from overplot.telemetry.sources import read_table
from table import header, row

TESTPOINT = "DEMO-TP1-600FPS-H10K"
GAP_S = 30.0


def write_file(path: Path, flights: list[Flight]) -> float:
    """The flights one after the other, ``GAP_S`` of no data between them; their flight
    time, s."""
    channels = list(flights[0].channels)
    offset, flown = 0.0, 0.0
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["t", *channels])
        for flight in flights:
            times = [t for t, _ in flight.frames]
            for t, values in flight.frames:
                writer.writerow([f"{t + offset:.4f}", *(values[c] for c in channels)])
            flown += times[-1] - times[0]
            offset += times[-1] + GAP_S
    return flown


def records_of(path: Path) -> list[Record]:
    """Every lateral maneuver of a file, as ``overplot identify`` reads it."""
    form = AXES["lateral"]
    data = read_table(path)
    windows = maneuver_windows(data.t_s, {c: data.channel(c) for c in form.inputs})
    return [record_from_table(data, inputs=form.inputs, outputs=form.outputs,
                              start_s=s, end_s=e, name=path.name) for s, e in windows]  # fmt: skip


def best_of(repeats: int, run) -> float:  # type: ignore[no-untyped-def]
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    folder = Path(tempfile.mkdtemp(prefix="bench-identify-"))
    text = resources.files("overplot").joinpath("cards/demo.toml").read_text(encoding="utf-8")
    point = {p.name: p for p in parse_cards(text, source="demo.toml")}[TESTPOINT]
    build_bank([replace(point)], folder / "bank", workers=1)
    card = ModelBank(folder / "bank").cards(TESTPOINT)["lateral"]
    fig7 = script("x29-fig7")
    files, flown_s = [], 0.0
    for name, seeds in (("A.csv", (1, 2)), ("B.csv", (3, 4))):
        flights = [fly(fig7, aircraft="demo", seed=s, instrumented=True) for s in seeds]
        flown_s += write_file(folder / name, flights)
        files.append(folder / name)

    records: list[Record] = []
    read_s = best_of(3, lambda: [records_of(f) for f in files])
    for f in files:
        records += records_of(f)
    assert len(records) == 4, [r.name for r in records]
    joint = identify_card(card, records)
    assert joint.estimate.converged
    joint_s = best_of(3, lambda: identify_card(card, records))
    one_s = best_of(3, lambda: identify_card(card, records[:1]))
    check_s = best_of(3, lambda: check_model(joint.model, records))
    command = [sys.executable, "-m", "overplot.cli", "identify", *map(str, files),
               "--maneuver", "all", "--models", str(folder / "bank"), "--testpoint", TESTPOINT,
               "--json"]  # fmt: skip
    command_s = best_of(2, lambda: subprocess.run(command, check=True, capture_output=True))

    header("baseline", f"lateral, {TESTPOINT}: 4 x29-fig7 maneuvers in 2 CSV files, "
           f"{sum(r.frames for r in records)} frames at 40 Hz, {flown_s:.0f} s of flight; "
           f"converged in {joint.estimate.iterations} iterations")  # fmt: skip
    row("identify 4 maneuvers jointly (s) vs their flight time", joint_s, flown_s)
    row("identify 4 maneuvers jointly (s) vs 1 maneuver", joint_s, one_s, digits=3)
    row("read 2 files, find the 4 maneuvers (s) vs the flight time", read_s, flown_s, digits=3)
    row("check the model on the 4 maneuvers (s) vs the flight time", check_s, flown_s, digits=3)
    row("`identify A B --maneuver all`, a fresh process (s) vs flight", command_s, flown_s)
    print("\ntarget: identify 4 maneuvers in 2 files in under 10 s")


if __name__ == "__main__":
    main()
