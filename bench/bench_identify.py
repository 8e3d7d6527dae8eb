"""Benchmark of identification from flight files: 4 maneuvers in 2 files, in seconds.

The files are the committed ground-station files of examples/flight/ (JSBSim's 737 flown by
its own flight-control system, 25 Hz, the station's names and SI units read through its map,
two lateral maneuvers in each with a 30 s gap between them). ``overplot identify F1 F2
--maneuver all`` finds the 4 maneuvers and estimates the lateral derivatives jointly from the
F-16's card at the same condition (a model of another aircraft). The baselines, measured in
the same run: the flight time of the data (the ratio says how many times faster than the
flight the answer comes), and the identification from one maneuver. Run: ``make bench``.
Target (issue 15): under 10 s.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

from overplot.analysis.airframe import AXES, flown_condition
from overplot.analysis.from_file import FileManeuvers, file_maneuvers
from overplot.analysis.identify import identify_card
from overplot.analysis.records import Record
from overplot.analysis.validation import check_model
from overplot.bank.bank import ModelBank
from overplot.bank.build import build_bank
from overplot.bank.testpoints import load_cards
from overplot.telemetry.channel_map import ChannelMap
from overplot.telemetry.sources import read_table
from table import best_of, header, row

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "flight"
FILES = (EXAMPLES / "gs737-flight1.csv", EXAMPLES / "gs737-flight2.parquet")
MAP = EXAMPLES / "gs737.toml"
TESTPOINT = "GS737-V425-H15900"


def maneuvers_of(path: Path) -> FileManeuvers:
    """Every lateral maneuver of a file, as ``overplot identify`` reads it."""
    return file_maneuvers(read_table(path, ChannelMap.load(MAP)), AXES["lateral"])


def main() -> None:
    folder = Path(tempfile.mkdtemp(prefix="bench-identify-"))
    build_bank(load_cards(EXAMPLES / "cards.toml"), folder / "bank", workers=1)
    card = ModelBank(folder / "bank").cards(TESTPOINT)["lateral"]

    read_s = best_of(3, lambda: [maneuvers_of(f) for f in FILES])
    records: list[Record] = []
    flown: dict[str, list[float]] = {}
    flight_s = 0.0
    for f in FILES:
        found = maneuvers_of(f)
        numbers = list(range(1, len(found.windows) + 1))
        records += found.records(numbers, name=f.name)
        for channel, values in found.flown_samples(numbers).items():
            flown.setdefault(channel, []).extend(values.tolist())
        flight_s += sum(end - start for start, end in found.windows)
    assert len(records) == 4, [r.name for r in records]
    condition = flown_condition(card, flown)

    def identify(chosen: list[Record]) -> object:
        return identify_card(card, chosen, condition=condition)

    joint = identify_card(card, records, condition=condition)
    assert joint.estimate.converged
    joint_s = best_of(3, lambda: identify(records))
    one_s = best_of(3, lambda: identify(records[:1]))
    check_s = best_of(3, lambda: check_model(joint.model, records))
    command = [sys.executable, "-m", "overplot.cli", "identify", *map(str, FILES),
               "--map", str(MAP), "--maneuver", "all", "--models", str(folder / "bank"),
               "--testpoint", TESTPOINT, "--json"]  # fmt: skip
    command_s = best_of(2, lambda: subprocess.run(command, check=True, capture_output=True))

    header("baseline", f"lateral, {TESTPOINT}: 4 maneuvers of JSBSim's 737 in 2 files "
           f"(CSV, Parquet), {sum(r.frames for r in records)} frames at 25 Hz, {flight_s:.0f} s "
           f"of flight; from the F-16's card, converged in {joint.estimate.iterations} "
           f"iterations, {len(joint.estimate.names)} derivatives")  # fmt: skip
    row("identify 4 maneuvers jointly (s) vs their flight time", joint_s, flight_s)
    row("identify 4 maneuvers jointly (s) vs 1 maneuver", joint_s, one_s, digits=3)
    row("read 2 files, find the 4 maneuvers (s) vs the flight time", read_s, flight_s, digits=3)
    row("check the model on the 4 maneuvers (s) vs the flight time", check_s, flight_s, digits=3)
    row("`identify F1 F2 --maneuver all`, a fresh process (s) vs flight", command_s, flight_s)
    print("\ntarget: identify 4 maneuvers in 2 files in under 10 s")


if __name__ == "__main__":
    main()
