"""The live demo flies its sequence again and again: each repetition is a new sample of the
instruments (its own noise and tremor), so a repeated maneuver does not give an
identification equal to every digit (issue 15)."""

from __future__ import annotations

import threading

import numpy as np

from overplot.cli.demo_run import fly_into
from overplot.pool import DataPool
from overplot.sim.pilot import demo_sequence
from overplot.telemetry.frame import Frame


def test_each_repetition_of_the_live_demo_has_noise_of_its_own() -> None:
    cycle_s = demo_sequence(34.0).duration_s
    pool: DataPool[Frame] = DataPool()
    frames = pool.subscribe(maxsize=10_000)
    fly_into(pool, duration_s=2 * cycle_s, stop=threading.Event(), realtime=False)
    flown = []
    while (frame := frames.get_nowait()) is not None:
        flown.append(frame)
    first = [f for f in flown if f.t_s < cycle_s - 1e-9]
    second = [f for f in flown if f.t_s >= cycle_s - 1e-9]
    assert len(first) == len(second) > 1000
    # the same script, flown from the same trim: the two repetitions agree to the noise...
    q_first = np.array([f.value("q_dps") for f in first])
    q_second = np.array([f.value("q_dps") for f in second])
    assert np.nanmax(np.abs(q_first - q_second)) < 1.0  # deg/s: the same maneuvers
    # ...and differ by it: the instruments' noise is not the same digits again
    differ = q_first != q_second
    assert differ.mean() > 0.9
