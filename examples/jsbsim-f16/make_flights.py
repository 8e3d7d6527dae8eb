"""Make the example flights of JSBSim's F-16 flown by its own flight-control system (README.md).

    python examples/jsbsim-f16/make_flights.py --out DIR

For each flight: the pilot's controls, drawn by overplot's scripted pilot (``sim.pilot.Pilot``:
its hand's lag and tremor, seed 0) at the telemetry's 40 Hz, written to ``NAME.inputs.csv``;
then ``overplot sim --aircraft jsbsim:f16 --vt 600 --alt 15000 --inputs NAME.inputs.csv
--fast --out NAME.csv`` flies them (the recorded pilot, sampled at the same frames, gives the
same controls), which writes ``NAME.truth.json`` beside the telemetry: when each actuator moved
at its rate limit or sat at its travel limit, judged at JSBSim's 120 Hz step. Deterministic
(JSBSim, the pilot and the instruments' noise are seeded), and about 2 s a flight: the tests
make them in a temporary folder rather than commit 3 MB of CSV.
"""

from __future__ import annotations

import argparse
import csv
import subprocess
import sys
from pathlib import Path

from overplot.channels import PILOT_CONTROLS
from overplot.sim.pilot import Input, Pilot, Script

AIRCRAFT = "jsbsim:f16"
VT_FPS = 600.0
ALT_FT = 15000.0
DT_S = 0.025  # the card's dt_s, 40 Hz
TESTPOINT = "JSBF16-V600-H15K"
CARDS = Path(__file__).with_name("cards.toml")

FLIGHTS = {
    # (a) the rap: the stick pushed 3 in for 0.15 s from trim; the elevator moves at its
    # rate limit twice, for 75 and 92 ms (three 40 Hz samples each).
    "rap": Script("jsbsim-rap", "a nose-down rap", 10.0,
                  (Input("rap", "stick_pitch_in", 4.0, -3.0, 0.15),)),
    # (b) pitch doublets small enough to stay linear: no limit reached (0.3 in would put the
    # elevator on its rate limit for one 120 Hz step at each reversal).
    "pitch-doublets": Script("jsbsim-pitch-doublets", "two small pitch doublets", 16.0,
                             (Input("doublet", "stick_pitch_in", 3.0, 0.2, 0.5),
                              Input("doublet", "stick_pitch_in", 9.0, 0.2, 1.0))),
    # (c) a lateral stick doublet: roll rates of 24 deg/s, a yaw response under 1 deg/s.
    "lateral": Script("jsbsim-lateral", "a lateral stick doublet, small yaw", 20.0,
                      (Input("doublet", "stick_roll_in", 3.0, 0.6, 1.0),)),
}  # fmt: skip


def write_inputs(plan: Script, path: Path, *, seed: int = 0) -> None:
    """The pilot's controls of ``plan`` at the frames, as a flight file ``--inputs`` reads."""
    pilot = Pilot(plan, dt_s=DT_S, seed=seed)
    with path.open("w", newline="") as file:
        out = csv.writer(file)
        out.writerow(["t", *PILOT_CONTROLS])
        for k in range(round(plan.duration_s / DT_S)):
            controls = pilot.controls(k * DT_S)
            out.writerow([f"{k * DT_S:.3f}", *(repr(controls[c]) for c in PILOT_CONTROLS)])


def make(name: str, out: Path) -> Path:
    """Fly the flight ``name`` into ``out``: ``NAME.csv`` and its ``NAME.truth.json``."""
    out.mkdir(parents=True, exist_ok=True)
    inputs, telemetry = out / f"{name}.inputs.csv", out / f"{name}.csv"
    write_inputs(FLIGHTS[name], inputs)
    subprocess.run(
        [sys.executable, "-m", "overplot.cli", "sim", "--aircraft", AIRCRAFT,
         "--vt", str(VT_FPS), "--alt", str(ALT_FT), "--inputs", str(inputs), "--fast",
         "--out", str(telemetry)],
        check=True, capture_output=True, text=True,
    )  # fmt: skip
    return telemetry


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, required=True, help="folder for the flights")
    args = parser.parse_args()
    for name in FLIGHTS:
        print(make(name, args.out))


if __name__ == "__main__":
    main()
