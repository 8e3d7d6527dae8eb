"""Make the example flight files: JSBSim's 737, flown by its own flight-control system, written
as a ground station writes them (its own names, SI units, the aileron the other way round,
instrument noise, a small trim bias, a recorder paused between maneuvers).

    python examples/flight/make_flight_files.py [--out DIR]

Deterministic: every random number comes from a seeded generator, so the files it makes are
the committed ones, bit for bit. README.md says what each file holds.
"""

from __future__ import annotations

import argparse
import csv
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from overplot.aircraft.model import FlightCondition
from overplot.aircraft.registry import linearize_aircraft, make_aircraft, trim_aircraft
from overplot.sim.pilot import Input, Script
from overplot.sim.run import fly
from overplot.units import UNITS

AIRCRAFT = "jsbsim:737"
CONDITION = FlightCondition(alt_ft=15900.0, vt_fps=425.0)
RATE_HZ = 25.0
TIME_START_S = 41400.0  # the ground station's clock: seconds of the day (11:30:00)
QUIET_S = 5.0  # recorded trim before each maneuver
RECORDED_S = 36.0  # recorded per maneuver, quiet trim included
GAP_S = 30.0  # the recorder paused between the two maneuvers of a file


@dataclass(frozen=True)
class Parameter:
    """One ground-station parameter: the overplot channel it measures, its unit in the file
    (overplot's unit suffix), its sign against overplot's, the white noise (rms) and constant
    bias of its instrument, both in the channel's unit, and its decimals in the CSV."""

    channel: str
    unit: str | None
    noise: float = 0.0
    bias: float = 0.0
    sign: float = 1.0
    decimals: int = 5


# The ground station's parameters, in its order; noise and bias are added in overplot's sign
# and unit (deg, deg/s, ...), before the station's sign and its conversion to SI.
PARAMETERS: dict[str, Parameter] = {
    "AOA": Parameter("alpha_deg", "rad", noise=0.05),
    "BETA": Parameter("beta_deg", "rad", noise=0.05, bias=0.15),
    "P_BODY": Parameter("p_dps", "radps", noise=0.1, bias=0.12),
    "Q_BODY": Parameter("q_dps", "radps", noise=0.1, bias=-0.06),
    "R_BODY": Parameter("r_dps", "radps", noise=0.1, bias=0.08),
    "PHI": Parameter("phi_deg", "rad", noise=0.05),
    "THETA": Parameter("theta_deg", "rad", noise=0.05),
    "NZ": Parameter("nz_g", "g", noise=0.005, decimals=4),
    "NY": Parameter("ny_g", "g", noise=0.003, decimals=4),
    "TAS": Parameter("vt_fps", "mps", noise=0.3, decimals=3),
    "ALT": Parameter("alt_ft", "m", noise=2.0, decimals=2),
    "DA_POS": Parameter("aileron_deg", "rad", noise=0.05, bias=0.2, sign=-1.0),
    "DE_POS": Parameter("elevator_deg", "rad", noise=0.05, bias=0.1),
    "DR_POS": Parameter("rudder_deg", "rad", noise=0.05, bias=-0.15),
    "STK_LAT": Parameter("stick_roll_in", "m", noise=0.005),
    "STK_LON": Parameter("stick_pitch_in", "m", noise=0.005),
    "PED_POS": Parameter("pedal_in", "m", noise=0.005),
    "THR_LVR": Parameter("throttle", None, decimals=4),
}
TIME_PARAMETER = "TIME"


def _si(value: np.ndarray, channel: str, unit: str | None) -> np.ndarray:
    """A channel's values (in the unit its name carries) in the file's unit."""
    if unit is None:
        return value
    own = UNITS[channel.rsplit("_", 1)[1]]
    return value * own.si_factor / UNITS[unit].si_factor


def _lateral(aileron_in: float, aileron_s: float, pedal_in: float, pedal_s: float) -> Script:
    # One flight: a quiet trim, the aileron doublet, its free response; then (the recorder
    # paused for GAP_S, the aircraft flying on) a quiet trim, the rudder doublet, its response.
    second = RECORDED_S + GAP_S + QUIET_S
    return Script(
        "gs-lateral", "aileron doublet; recorder paused; rudder doublet",
        2 * RECORDED_S + GAP_S,
        (Input("doublet", "stick_roll_in", QUIET_S, aileron_in, aileron_s),
         Input("doublet", "pedal_in", second, pedal_in, pedal_s)),
    )  # fmt: skip


def _pitch() -> Script:
    return Script(
        "gs-pitch", "a 3-2-1-1 then an elevator doublet on the pitch stick", 2 * RECORDED_S,
        (Input("3211", "stick_pitch_in", QUIET_S, 0.4, 0.6),
         Input("doublet", "stick_pitch_in", RECORDED_S + QUIET_S, 0.5, 1.0)),
    )  # fmt: skip


@dataclass(frozen=True)
class FlightFile:
    name: str
    plan: Script
    seed: int
    gap: bool  # rows between the two maneuvers dropped (the recorder paused)


FILES = (
    FlightFile("gs737-flight1.csv", _lateral(0.8, 1.0, 0.6, 1.5), seed=1, gap=True),
    FlightFile("gs737-flight2.parquet", _lateral(1.1, 0.8, 0.9, 1.2), seed=2, gap=True),
    FlightFile("gs737-pitch.csv", _pitch(), seed=3, gap=False),
)


def recorded(plan: Script, *, gap: bool) -> tuple[np.ndarray, dict[str, np.ndarray], Any]:
    """Fly ``plan`` (no overplot instrumentation: the station's own is added later) and keep
    the rows the recorder wrote: source times from 0, the channels' true values, the truth."""
    flight = fly(plan, aircraft=AIRCRAFT, condition=CONDITION, rate_hz=RATE_HZ,
                 instrumented=False, seed=0)  # fmt: skip
    t = np.array([t for t, _ in flight.frames])
    keep = (t < RECORDED_S) | (t >= RECORDED_S + GAP_S) if gap else np.ones(t.size, dtype=bool)
    values = {c: np.array([v[c] for _, v in flight.frames])[keep] for c in flight.channels}
    return t[keep], values, flight.truth


def station_columns(
    t_s: np.ndarray, truth: dict[str, np.ndarray], seed: int
) -> dict[str, np.ndarray]:
    """What the ground station writes: its names, SI units, its signs, noise and bias."""
    rng = np.random.default_rng(seed)
    columns = {TIME_PARAMETER: np.round(TIME_START_S + t_s, 3)}
    for name, p in PARAMETERS.items():
        measured = truth[p.channel] + p.bias + p.noise * rng.standard_normal(t_s.size)
        columns[name] = p.sign * _si(measured, p.channel, p.unit)
    return columns


def write_csv(path: Path, columns: dict[str, np.ndarray]) -> None:
    decimals = {TIME_PARAMETER: 3} | {n: p.decimals for n, p in PARAMETERS.items()}
    with path.open("w", newline="", encoding="ascii") as f:
        out = csv.writer(f, lineterminator="\n")
        out.writerow(columns)
        for row in zip(*columns.values(), strict=True):
            out.writerow(f"{v:.{decimals[n]}f}" for n, v in zip(columns, row, strict=True))


def write_parquet(path: Path, columns: dict[str, np.ndarray]) -> None:
    # The station's time in float64 (seconds of the day need it), its measurements in float32.
    arrays = {
        n: pa.array(v if n == TIME_PARAMETER else v.astype(np.float32)) for n, v in columns.items()
    }
    pq.write_table(pa.table(arrays), path, compression="zstd")


def linear_truth() -> dict[str, Any]:
    """The 737's own linear model at the condition (``overplot linearize jsbsim:737 --vt 425
    --alt 15900 --json``): the truth an identification is checked against."""
    model = make_aircraft(AIRCRAFT)
    point = trim_aircraft(model, CONDITION)
    linear = linearize_aircraft(model, point)
    return {
        "states": list(linear.states),
        "inputs": list(linear.inputs),
        "outputs": list(linear.outputs),
        "A": linear.A.tolist(),
        "B": linear.B.tolist(),
        "trim_controls": point.controls,
    }


def make(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    truth: dict[str, Any] = {
        "aircraft": AIRCRAFT,
        "condition": {"vt_fps": CONDITION.vt_fps, "alt_ft": CONDITION.alt_ft},
        "rate_hz": RATE_HZ,
        "time_start_s": TIME_START_S,
        "parameters": {
            n: {
                "channel": p.channel,
                "unit": p.unit or "1",
                "sign": p.sign,
                "noise": p.noise,
                "bias": p.bias,
            }
            for n, p in PARAMETERS.items()
        },
        "files": {},
        "linear_model": linear_truth(),
    }
    for spec in FILES:
        t_s, values, flown = recorded(spec.plan, gap=spec.gap)
        columns = station_columns(t_s, values, spec.seed)
        path = out / spec.name
        (write_parquet if path.suffix == ".parquet" else write_csv)(path, columns)
        truth["files"][spec.name] = {
            "seed": spec.seed,
            "maneuvers": [
                {**m, "t_start": TIME_START_S + m["t_start"], "t_end": TIME_START_S + m["t_end"]}
                for m in flown["maneuvers"]
            ],
            "gap_s": [TIME_START_S + RECORDED_S, TIME_START_S + RECORDED_S + GAP_S]
            if spec.gap
            else None,
            "trim_commands": flown["trim"]["commands"],
        }
    text = json.dumps(truth, indent=1, default=float)
    (out / "gs737.truth.json").write_text(text + "\n", encoding="utf-8")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).parent, help="folder")
    make(parser.parse_args().out)


if __name__ == "__main__":
    main()
