"""Benchmark of the campaign's batch path (``compare.batch``) against the live path
(``compare.replay``, the reference), measured in the same run on the same flight.

The flight: the demo campaign's 38 s of fig6 and fig7 at 40 Hz (``sim.pilot.demo_sequence``),
flown once and repeated end to end to an hour (the demo flown for longer drifts off its test
point). Both paths run the linear models with their detectors and metrics (no nonlinear
prediction). The live path is timed over ``LIVE_S`` of it (it is steady: its cost is per
frame) and quoted per hour. Target (issue 18): >= 20,000x real time on one core. Beside the
wall times, each path's CPU time (``time.process_time``, the best of the same runs): on a
machine shared with other work the wall time is partly the scheduler's. "On one core": the
BLAS behind numpy is held to one thread (``ONE_THREAD``: the file runs itself again with it
set, as it must be before numpy loads; a pool's idle threads spin, and their CPU time counts).
Run: ``python bench/bench_campaign.py`` (``make bench``).
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable
from importlib import resources
from pathlib import Path
from tempfile import TemporaryDirectory

import numpy as np

from overplot.bank.bank import ModelBank
from overplot.bank.build import build_bank
from overplot.bank.testpoints import parse_cards
from overplot.channels import Schema
from overplot.compare.batch import FlightArrays, batch_replay
from overplot.compare.replay import replay
from overplot.lti.simulate import simulate
from overplot.sim.pilot import demo_sequence
from overplot.sim.run import fly
from overplot.telemetry.frame import Frame
from table import best_of, header, row

HOUR_S = 3600.0
LIVE_S = 300.0  # the live path's sample of the hour
BATCH_REPEATS = 5  # the batch rows: best of 5 runs (wall and CPU)
TESTPOINT = "DEMO-TP1-600FPS-H10K"
ONE_THREAD = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def hour_of_flight(seconds: float) -> FlightArrays:
    """The demo campaign's flight, repeated end to end to ``seconds``."""
    flight = fly(demo_sequence(38.0), seed=1)
    names = tuple(flight.channels)
    t1 = np.array([t for t, _ in flight.frames])
    v1 = np.array([[v[c] for c in names] for _, v in flight.frames])
    period = round(t1[-1] - t1[0] + (t1[1] - t1[0]), 9)
    reps = int(np.ceil(seconds / period))
    t = np.concatenate([np.round(t1 + k * period, 9) for k in range(reps)])
    keep = t <= t1[0] + seconds
    return FlightArrays(t[keep], names, np.vstack([v1] * reps)[keep])


def frames(flight: FlightArrays, seconds: float) -> list[Frame]:
    schema = Schema.of(list(flight.names))
    n = int(np.searchsorted(flight.t_s, flight.t_s[0] + seconds))
    return [Frame(float(t), schema, flight.values[k]) for k, t in enumerate(flight.t_s[:n])]


def cpu_best_of(repeats: int, run: Callable[[], object]) -> float:
    """The least CPU time of this process over ``repeats`` runs (s)."""
    times = []
    for _ in range(repeats):
        start = time.process_time()
        run()
        times.append(time.process_time() - start)
    return min(times)


def main() -> None:
    if any(os.environ.get(k) != v for k, v in ONE_THREAD.items()):
        os.execve(sys.executable, [sys.executable, *sys.argv], {**os.environ, **ONE_THREAD})
    text = resources.files("overplot").joinpath("cards/demo.toml").read_text(encoding="utf-8")
    point = next(p for p in parse_cards(text, source="demo.toml") if p.name == TESTPOINT)
    with TemporaryDirectory() as folder:
        build_bank([point], Path(folder), workers=1)
        cards = ModelBank(Path(folder)).cards(TESTPOINT)
    flight = hour_of_flight(HOUR_S)
    span_s = float(flight.t_s[-1] - flight.t_s[0])
    sample = frames(flight, LIVE_S)
    header(
        "live",
        f"one hour of the demo's 40 Hz flight ({flight.t_s.size} frames), {TESTPOINT}'s "
        f"{' and '.join(f'{c.model.order}-state' for c in cards.values())} cards; load "
        f"{os.getloadavg()[0]:.1f}; BLAS on one thread; {time.strftime('%Y-%m-%d')}",
    )
    # at 0.2 s a run, best of 2 was +-15 % on a busy machine
    batch_s = best_of(BATCH_REPEATS, lambda: batch_replay(flight, cards))
    batch_cpu_s = cpu_best_of(BATCH_REPEATS, lambda: batch_replay(flight, cards))
    start, cpu = time.perf_counter(), time.process_time()
    replay(sample, cards, nonlinear=False)
    live_s = (time.perf_counter() - start) * span_s / LIVE_S
    live_cpu_s = (time.process_time() - cpu) * span_s / LIVE_S
    u = {c.axis: np.zeros((flight.t_s.size, len(c.model.inputs))) for c in cards.values()}
    sim_s = best_of(3, lambda: [simulate(c.model, u[c.axis]) for c in cards.values()])
    row("an hour through the engine, s", batch_s, live_s, digits=3)
    row("times real time", span_s / batch_s, span_s / live_s, digits=0, higher_is_better=True)
    row("an hour through the engine, CPU s", batch_cpu_s, live_cpu_s, digits=3)
    row("times real time, CPU", span_s / batch_cpu_s, span_s / live_cpu_s, digits=0,
        higher_is_better=True)  # fmt: skip
    row("the lifted simulation alone, an hour of both cards, ms", sim_s * 1e3, digits=1)
    row("its share of the batch path, %", 100 * sim_s / batch_s, digits=1)
    print("target: batch >= 20,000x real time")


if __name__ == "__main__":
    main()
