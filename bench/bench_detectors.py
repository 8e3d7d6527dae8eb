"""Benchmark of the detectors (issue 16): false alarms per simulated hour on quiet, noisy,
quantized data, and what the detectors cost per frame against the engine's p99.

False alarms: two simulated hours of hands-off trimmed flight (the demo simulator's noise,
quantization and tremor, 30 s repeated with fresh seeds) through the comparison session,
initialized once; every rate saturation, position limit and demand event is a false alarm
(the simulator's truth has the actuators on no limit). Baseline, on the same rates: the old
rule, the 5-sample slope within 10 % of the limit for three frames. Then two hours of the
demo's own positions quantized and noisy, synthetic, as the tests make them, with the surface
wandering at up to a third of its rate limit.

Cost: the demo's x29-fig6 then x29-fig7, three times, through the engine (the live path of
bench_engine, nonlinear prediction off), each frame timed, and inside it each call of the
session's ``Detection`` (rates, rate saturation, position limits, demands, divergence) and of
the parts issue 16 added (the rule from the differences, the demand watches).
Targets: 0 false alarms an hour; the added parts' p99 per frame no more than 10 % of the
engine's p99 per frame.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from importlib import resources
from typing import Any

import numpy as np

from overplot.bank.build import build_testpoint
from overplot.bank.testpoints import parse_cards
from overplot.compare.detection import Detection
from overplot.compare.detectors import SpanDetector
from overplot.compare.replay import Engine
from overplot.compare.saturation import BurstDetector, PositionNoise, limit_step_threshold
from overplot.compare.session import ComparisonSession
from overplot.lti.card import ModelCard, SurfaceLimits
from overplot.sim.measurement import FLIGHT_TEST_INSTRUMENTATION
from overplot.sim.pilot import Script, script
from overplot.sim.run import fly
from overplot.sim.sinks import telemetry_frame
from overplot.telemetry.frame import Frame
from table import header, row

TESTPOINT = "DEMO-TP1-600FPS-H10K"
HOURS = 2.0
CYCLE_S = 30.0
LIMIT_KINDS = ("rate_saturation", "position_limit", "demanded_rate", "demanded_travel")


def demo_cards() -> dict[str, ModelCard]:
    text = resources.files("overplot").joinpath("cards/demo.toml").read_text()
    point = next(p for p in parse_cards(text) if p.name == TESTPOINT)
    return {card.axis: card for card in build_testpoint(point)}


def quiet_hours(cards: dict[str, ModelCard]) -> tuple[int, int, float]:
    """(false alarms, the old rule's on the same rates, seconds run)."""
    session = ComparisonSession(cards)
    limits = {s: lim for c in cards.values() for s, lim in c.limits.items()}
    old = {s: SpanDetector("old", s, hold_s=0.05, bridge_s=0.1) for s in limits}
    old_alarms = 0
    cycles = round(HOURS * 3600 / CYCLE_S)
    start = time.perf_counter()
    for cycle in range(cycles):
        flight = fly(Script("quiet", "hands off", CYCLE_S, ()), seed=100 + cycle)
        for t, values in flight.frames:
            frame = telemetry_frame(cycle * CYCLE_S + t, values)
            for p in session.process(frame):
                for s, rate in p.rates_dps.items():
                    rate_limit = limits[s].rate_dps
                    on = rate_limit is not None and abs(rate) >= 0.9 * rate_limit
                    event = old[s].update(p.t_s, math.isfinite(rate) and on)
                    old_alarms += event is not None and event.t_end is None
            if session.t_init is None and t >= 1.0:
                session.initialize()
    session.close()
    alarms = sum(e.kind in LIMIT_KINDS for e in session.events)
    return alarms, old_alarms, time.perf_counter() - start


def synthetic_hours() -> int:
    """False alarms of the rate rule on two hours of a wandering elevator, quantized and
    noisy as the demo's instrumentation has it."""
    dt, rate_limit = 0.025, 60.0
    noise = FLIGHT_TEST_INSTRUMENTATION["elevator_deg"]
    rng = np.random.default_rng(16)
    t = np.arange(round(HOURS * 3600 / dt)) * dt
    # up to 20 deg/s: 2.0 * 2 pi 1.0 + 0.4 * 2 pi 3.0 ~ 20 deg/s
    truth = 2.0 * np.sin(2 * math.pi * 1.0 * t) + 0.4 * np.sin(2 * math.pi * 3.0 * t + 1.0)
    x = np.round((truth + noise.noise * rng.standard_normal(t.size)) / noise.lsb) * noise.lsb
    quiet = PositionNoise.of((np.round(noise.noise * rng.standard_normal(20) / noise.lsb)
                              * noise.lsb).tolist())  # fmt: skip
    threshold = limit_step_threshold(rate_limit, dt, quiet)
    assert threshold is not None
    burst = BurstDetector("elevator_deg", SurfaceLimits(-25, 25, rate_limit), threshold=threshold,
                          dt_s=dt)  # fmt: skip
    alarms = 0
    for k, v in enumerate(x.tolist()):
        event = burst.update(k * dt, v)
        alarms += event is not None and event.t_end is None
    return alarms


def timed(fn: Callable[..., Any], into: list[int]) -> Callable[..., Any]:
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        start = time.perf_counter_ns()
        try:
            return fn(*args, **kwargs)
        finally:
            into.append(time.perf_counter_ns() - start)

    return wrapper


def cost(cards: dict[str, ModelCard]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per frame, µs: the engine's whole time, the detectors' share of it (every call of the
    session's ``Detection``), and the part issue 16 added (the rate rule from the differences
    and the demand watches)."""
    frames: list[Frame] = []
    t0 = 0.0
    for name in ("x29-fig6", "x29-fig7") * 3:
        flight = fly(script(name), seed=1, t_offset_s=t0)
        frames += [telemetry_frame(t, v) for t, v in flight.frames]
        t0 = frames[-1].t_s + 0.025
    spent: list[int] = []
    added: list[int] = []
    patched = [(Detection, "surfaces", spent), (Detection, "diverge", spent),
               (Detection, "_note_demands", added), (BurstDetector, "update", added)]  # fmt: skip
    originals = [(cls, name, getattr(cls, name)) for cls, name, _ in patched]
    for cls, name, into in patched:
        setattr(cls, name, timed(getattr(cls, name), into))
    try:
        engine = Engine(ComparisonSession(cards), keep_all=False)
        whole, detectors, new = [], [], []
        for k, frame in enumerate(frames):
            spent.clear()
            added.clear()
            start = time.perf_counter_ns()
            engine.feed(frame)
            whole.append(time.perf_counter_ns() - start)
            detectors.append(sum(spent))
            new.append(sum(added))
            if k == 40:
                engine.initialize()
        engine.finish()
    finally:
        for cls, name, original in originals:
            setattr(cls, name, original)
    return (np.array(whole[41:]) / 1e3, np.array(detectors[41:]) / 1e3,
            np.array(new[41:]) / 1e3)  # fmt: skip


def main() -> None:
    cards = demo_cards()
    alarms, old_alarms, run_s = quiet_hours(cards)
    synthetic = synthetic_hours()
    whole, detectors, added = cost(cards)
    header("baseline", f"demo test point {TESTPOINT}, 40 Hz, {HOURS:g} simulated hours quiet")
    # no ratio: the target is zero
    row("quiet flight: false alarms per simulated hour", alarms / HOURS)
    row("quiet flight: the old rule's (5-sample slope) on the same rates", old_alarms / HOURS)
    row("synthetic wandering elevator: false alarms per hour", synthetic / HOURS)
    row("quiet flight through the session: multiples of real time",
        HOURS * 3600 / run_s, digits=0)  # fmt: skip
    row("detectors per frame p50 (us) vs the engine's p50",
        float(np.percentile(detectors, 50)), float(np.percentile(whole, 50)), digits=1)  # fmt: skip
    row("detectors per frame p99 (us) vs the engine's p99",
        float(np.percentile(detectors, 99)), float(np.percentile(whole, 99)), digits=1)  # fmt: skip
    row("issue 16's rules per frame p99 (us) vs the engine's p99",
        float(np.percentile(added, 99)), float(np.percentile(whole, 99)), digits=1)  # fmt: skip
    share = float(np.percentile(added, 99)) / float(np.percentile(whole, 99))
    print(f"\nissue 16's rules add {100 * share:.1f} % to the engine's p99 (target <= 10 %)")


if __name__ == "__main__":
    main()
