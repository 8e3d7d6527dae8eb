"""Gaps are data, not errors: a flight file of two maneuvers with a 30 s gap between them
(the recorder paused) is split at the gap, no maneuver window spans it, and identification
on the maneuver after the gap is the identification of that maneuver recorded alone."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from overplot.analysis.airframe import AXES, FLOWN_CHANNELS, flown_condition
from overplot.analysis.identify import identify_card
from overplot.analysis.records import record_from_channels
from overplot.analysis.windows import GAP_PERIODS, maneuver_windows, time_gaps
from overplot.bank.bank import ModelBank
from overplot.lti.card import ModelCard
from overplot.sim.pilot import Input, Script
from overplot.sim.run import Flight, fly

from ..conftest import DEMO_TP1

GAP_S = 30.0
# One lateral maneuver a flight: a roll-stick doublet, then a pedal doublet close enough
# (under MERGE_S) to be the same maneuver; the inputs act from 2.0 s to 5.5 s. The record
# stops before the free response has decayed (DECAY_S after the last input): a window must
# end at the gap, not run on into it.
ONE_MANEUVER = Script(
    "lateral-one",
    "a roll-stick doublet and a pedal doublet",
    9.0,
    (Input("doublet", "stick_roll_in", 2.0, 0.4, 0.5), Input("doublet", "pedal_in", 3.5, 0.6, 1.0)),
)
ACTING_S = (2.0, 5.5)
LATERAL = AXES["lateral"]


def _channels(flight: Flight) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    t = np.array([t for t, _ in flight.frames])
    return t, {c: np.array([v[c] for _, v in flight.frames]) for c in flight.channels}


@pytest.fixture(scope="module")
def two_flights() -> tuple[Flight, Flight]:
    return tuple(fly(ONE_MANEUVER, aircraft="demo", seed=s, instrumented=True) for s in (2, 3))


@pytest.fixture(scope="module")
def gapped(two_flights) -> tuple[np.ndarray, dict[str, np.ndarray], float]:
    """The two flights in one file, the second starting GAP_S after the first's last sample;
    and the second's time offset, s."""
    (t1, v1), (t2, v2) = (_channels(f) for f in two_flights)
    offset = t1[-1] + GAP_S - t2[0]
    t = np.concatenate([t1, t2 + offset])
    return t, {c: np.concatenate([v1[c], v2[c]]) for c in v1}, float(offset)


def test_no_window_spans_the_gap(gapped) -> None:
    t, values, offset = gapped
    before, after = t[t < offset][-1], offset + t[0]
    assert time_gaps(t) == [(before, after)]
    assert GAP_PERIODS * (t[1] - t[0]) < GAP_S
    windows = maneuver_windows(t, {c: values[c] for c in LATERAL.inputs})
    assert len(windows) == 2
    (_, end_1), (start_2, _) = windows
    assert end_1 <= before + (t[1] - t[0]) < after <= start_2  # neither reaches into the gap
    for (start, end), shift in zip(windows, (0.0, offset), strict=True):
        assert start < ACTING_S[0] + shift and ACTING_S[1] + shift < end
    assert time_gaps(t[t < offset]) == []  # a file without a gap has none


def test_identify_on_the_maneuver_after_the_gap(
    gapped, two_flights, demo_bank: ModelBank, demo_cards: dict[str, ModelCard], tmp_path: Path
) -> None:
    t, values, _ = gapped
    names = list(values)
    rows = np.column_stack([t] + [values[c] for c in names])
    lines = [",".join(["t", *names])] + [",".join(repr(float(v)) for v in row) for row in rows]
    (tmp_path / "flight.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")
    args = ["identify", "flight.csv", "--maneuver", "2", "--axis", "lateral", "--json"]
    args += ["--models", str(demo_bank.folder), "--testpoint", DEMO_TP1]
    run = subprocess.run(
        [sys.executable, "-m", "overplot.cli", *args],
        capture_output=True, text=True, timeout=300, cwd=tmp_path,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    assert "1 time gap(s)" in run.stderr and "no maneuver spans one" in run.stderr
    result = json.loads(run.stdout)
    assert result["converged"]
    # The same window of the second flight recorded alone (its own time) gives the same fit.
    # (found, as identify finds them, by the pilot's controls of the axis)
    start, end = maneuver_windows(t, {c: values[c] for c in LATERAL.controls})[1]
    t2, v2 = _channels(two_flights[1])
    # the window's samples, found in the file's time, taken from the flight by index
    keep = ((t >= start) & (t < end))[t.size - t2.size :]
    assert result["frames"] == keep.sum()
    alone = record_from_channels(
        t2[keep], {c: v2[c][keep] for c in v2}, inputs=LATERAL.inputs, outputs=LATERAL.outputs
    )
    # As the command does: the card's model rebuilt where the window was flown.
    flown = flown_condition(demo_cards["lateral"], {c: v2[c][keep] for c in FLOWN_CHANNELS})
    direct = identify_card(demo_cards["lateral"], [alone], condition=flown).estimate
    for name, entry in result["parameters"].items():
        assert entry["estimate"] == pytest.approx(direct.values[name], rel=1e-5), name


def test_an_input_that_was_not_flown_does_not_make_the_record_a_maneuver() -> None:
    """A stick left alone reads its sensor's noise: its largest departure is noise, and a
    fraction of it is crossed everywhere. It must not turn the whole record into one
    maneuver (what inspect and identify listed on a lateral file with a pitch stick)."""
    rng = np.random.default_rng(11)
    t = np.arange(0.0, 60.0, 0.04)
    doublet = np.where((t >= 10.0) & (t < 11.0), 0.8, 0.0) - np.where(
        (t >= 11.0) & (t < 12.0), 0.8, 0.0
    )
    flown = doublet + 0.005 * rng.standard_normal(t.size)
    untouched = 0.005 * rng.standard_normal(t.size)
    alone = maneuver_windows(t, {"stick_roll_in": flown})
    assert alone == [(pytest.approx(9.0), pytest.approx(16.0, abs=0.05))]
    assert maneuver_windows(t, {"stick_roll_in": flown, "stick_pitch_in": untouched}) == alone


def test_noise_sigma_is_the_sensor_noise_under_a_maneuver() -> None:
    from overplot.analysis.windows import noise_sigma

    rng = np.random.default_rng(12)
    t = np.arange(0.0, 60.0, 0.04)
    sigma = 0.05
    trace = 2.0 * np.sin(2 * np.pi * 0.1 * t) * (t > 20) + sigma * rng.standard_normal(t.size)
    # The median absolute deviation's standard error is about 1.67 sigma / sqrt(n) for a
    # Gaussian: 4 % at 1,500 samples; the sine's own steps (at most 0.05 a sample) add a bias.
    assert noise_sigma(trace) == pytest.approx(sigma, rel=0.12)
