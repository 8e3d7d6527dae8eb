"""Benchmark of the comparison engine: per-frame latency (a frame in -> its paired frame
out) with the demo's longitudinal (stick-driven, 21 states) and lateral models at 40 Hz, replay
throughput through the live path in multiples of real time, and three two-hour soaks: the
engine flying the demo's maneuvers; the display's live session (``server.live``: engine,
recorder, history ring, pool) with a pedal held the whole time (issue 14: a maneuver that never
goes quiet is closed at its maximum length); and the live session in quiet flight.

Baselines measured in the same run: the bare arithmetic of both models per frame (their
Steppers alone), the engine without the nonlinear prediction, and iterating the frames
without the engine.
Targets (issue 6): p99 <= 1 ms; replay >= 200x real time; resident memory after two hours
within 10 % of its value after ten minutes (issue 14: with a held input and in quiet flight too).

The larger model (issue 20): the same latencies and replay for the x29like (its stick-driven
pitch model of 43 states, three surfaces) flying the same scripts, against the demo's measured
in the same run. ``--no-soak`` leaves the two-hour soaks out.
"""

from __future__ import annotations

import sys
import tempfile
import time
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from cards import X29LIKE, testpoint_cards
from overplot.aircraft.model import FlightCondition
from overplot.aircraft.registry import make_aircraft, trim_aircraft
from overplot.bank.bank import ModelBank
from overplot.bank.build import build_bank
from overplot.bank.testpoints import parse_cards
from overplot.channels import Schema
from overplot.compare.maneuver import MAX_MANEUVER_S, TOO_LONG
from overplot.compare.replay import Engine, make_session, replay
from overplot.compare.session import ComparisonSession
from overplot.fcs.closed_loop import ClosedLoopAircraft
from overplot.fcs.compiled_loop import CompiledClosedLoop
from overplot.fcs.demo import flight_control_system
from overplot.lti.simulate import Stepper
from overplot.pool import DataPool
from overplot.record import Recorder
from overplot.server.fanout import Broadcaster
from overplot.server.live import LiveSession
from overplot.server.telemetry_stats import TelemetryStats
from overplot.sim.pilot import Script, script
from overplot.sim.run import fly
from overplot.sim.sinks import telemetry_frame
from overplot.telemetry.frame import Frame
from table import header, row

TESTPOINT = "DEMO-TP1-600FPS-H10K"
SOAK_S = 2 * 3600.0


def rss_mb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


def demo_frames(aircraft: str = "demo") -> tuple[list[Frame], float]:
    """x29-fig6 then x29-fig7 flown by ``aircraft``, as one stream of frames (the demo's
    sequence)."""
    schema: Schema | None = None
    frames: list[Frame] = []
    t0 = 0.0
    for name in ("x29-fig6", "x29-fig7"):
        flight = fly(script(name), aircraft=aircraft, seed=1, t_offset_s=t0)
        schema = schema or Schema.of(flight.channels)
        frames += [
            Frame(t, schema, np.array([v[c] for c in schema.names])) for t, v in flight.frames
        ]
        t0 = frames[-1].t_s + 0.025
    return frames, t0


def shifted(frames: list[Frame], offset_s: float) -> list[Frame]:
    return [Frame(f.t_s + offset_s, f.schema, f.values.copy()) for f in frames]


QUIET_CYCLE_S = 30.0
HELD_PEDAL_IN = 0.5  # well past the pedal's maneuver threshold (0.1 in)
INIT_FRAMES = 40  # initialized after the first second of trimmed flight


def quiet_frames() -> list[Frame]:
    """30 s of hands-off trimmed flight (the simulator's noise and tremor, no input)."""
    flight = fly(Script("quiet", "hands off", QUIET_CYCLE_S, ()), seed=2)
    return [telemetry_frame(t, v) for t, v in flight.frames]


def held(frames: list[Frame], pedal_in: float) -> list[Frame]:
    """The same flight with the pedal held at ``pedal_in``."""
    k = frames[0].schema.index("pedal_in")
    out = []
    for f in frames:
        values = f.values.copy()
        values[k] = pedal_in
        out.append(Frame(f.t_s, f.schema, values))
    return out


def live_soak(bank: ModelBank, folder: Path, *, pedal_in: float) -> dict[str, float]:
    """Two simulated hours through the display's live session (engine, recorder, history
    ring, data pool), as fast as possible: initialized after the first second of trimmed
    flight, then the pedal held at ``pedal_in`` (0: quiet flight) for the rest."""
    trimmed = quiet_frames()
    flown = held(trimmed, pedal_in) if pedal_in else trimmed
    pool: DataPool[Frame] = DataPool()
    live = LiveSession(
        bank=bank,
        frames=pool,
        viewers=Broadcaster(),
        stats=TelemetryStats(),
        testpoint=TESTPOINT,
        record_dir=folder,
        make_session=lambda cards: make_session(cards, nonlinear=False),
    )

    def take(frames: list[Frame]) -> None:
        for frame in frames:
            pool.publish(frame)
            live.process(frame)

    rss_10min = float("nan")
    most = 0
    start = time.perf_counter()
    take(trimmed[:INIT_FRAMES])
    live.initialize()
    take(flown[INIT_FRAMES:])
    for cycle in range(1, int(SOAK_S / QUIET_CYCLE_S)):
        take(shifted(flown, cycle * QUIET_CYCLE_S))
        assert live.engine is not None
        most = max(most, live.engine.retained_frames)
        if rss_10min != rss_10min and (cycle + 1) * QUIET_CYCLE_S >= 600.0:
            rss_10min = rss_mb()
    rss_2h = rss_mb()
    wall_s = time.perf_counter() - start
    assert live.engine is not None
    finished = list(live.engine.session.finished)
    live.close()
    return {
        "rss_10min": rss_10min,
        "rss_2h": rss_2h,
        "wall_s": wall_s,
        "maneuvers": len(finished),
        "too_long": sum(m.halted_by == TOO_LONG for m in finished),
        "most_frames": most,
    }


def closed_loop_ms(aircraft: str, frames: int = 800) -> tuple[float, float]:
    """The nonlinear closed loop alone (issue 18): ms a frame compiled, and in Python, over
    the same 20 s of doublets and a rap from a trim at 600 ft/s and 10,000 ft."""
    model, fcs = make_aircraft(aircraft), flight_control_system(aircraft)
    point = trim_aircraft(model, FlightCondition(alt_ft=10000.0, vt_fps=600.0))
    pilot = np.zeros((frames, 3))
    pilot[40:60, 0], pilot[60:80, 0], pilot[200:206, 0], pilot[300:320, 1] = 0.5, -0.5, -3, 0.5
    CompiledClosedLoop(ClosedLoopAircraft(model, fcs, point)).fly(pilot[:2])  # compile, load
    compiled = CompiledClosedLoop(ClosedLoopAircraft(model, fcs, point))
    start = time.perf_counter()
    for frame in pilot:  # a frame a call, as the engine steps it
        compiled.fly(frame)
    compiled_ms = (time.perf_counter() - start) / frames * 1e3
    python = ClosedLoopAircraft(model, fcs, point)
    start = time.perf_counter()
    for frame in pilot:
        python.true_outputs()
        python.advance_frame({"stick_pitch_in": frame[0], "stick_roll_in": frame[1],
                              "pedal_in": frame[2]})  # fmt: skip
    return compiled_ms, (time.perf_counter() - start) / frames * 1e3


def engine_figures(
    cards: dict[str, Any], frames: list[Frame], cycle_s: float, folder: Path
) -> dict[str, Any]:
    """Per-frame latencies (us) with and without the nonlinear prediction, the models' bare
    Stepper arithmetic, and replay's multiple of real time, of ``cards`` fed ``frames``."""
    # The nonlinear prediction's cost per frame: the whole engine with and without it.
    with_nonlinear = []
    engine = Engine(make_session(cards), keep_all=False)
    for k, frame in enumerate(frames):
        start = time.perf_counter_ns()
        engine.feed(frame)
        with_nonlinear.append(time.perf_counter_ns() - start)
        if k == 40:
            engine.initialize()
    nonlinear_us = np.array(with_nonlinear[41:]) / 1e3

    # Latency through the live path (recorder on, maneuvers scored as they end).
    engine = Engine(
        ComparisonSession(cards), recorder=Recorder(folder / "rec", meta={}), keep_all=False
    )
    samples = []
    for k, frame in enumerate(frames):
        start = time.perf_counter_ns()
        engine.feed(frame)
        samples.append(time.perf_counter_ns() - start)
        if k == 40:
            engine.initialize()
    engine.finish()
    live = np.array(samples[41:]) / 1e3
    steppers = [Stepper(c.model) for c in cards.values()]
    inputs = [np.zeros(len(c.model.inputs)) for c in cards.values()]
    bare = []
    for _ in range(len(live)):
        start = time.perf_counter_ns()
        for stepper, u in zip(steppers, inputs, strict=True):
            stepper.step(u)
        bare.append(time.perf_counter_ns() - start)
    bare_us = np.array(bare) / 1e3

    # Replay throughput, as fast as possible.
    start = time.perf_counter()
    replay(frames, cards, nonlinear=False)
    replay_s = time.perf_counter() - start
    start = time.perf_counter()
    for frame in frames:
        frame.as_dict()
    loop_s = time.perf_counter() - start
    return {
        "live": live,
        "bare": bare_us,
        "nonlinear": nonlinear_us,
        "realtime_x": cycle_s / replay_s,
        "loop_x": cycle_s / loop_s,
    }


def least_disturbed(
    cards: dict[str, Any], frames: list[Frame], cycle_s: float, folder: Path, repeats: int
) -> dict[str, float]:
    """``engine_figures``' percentiles over ``repeats`` runs, each the best of them (the run
    least disturbed by the machine's other work: a frame preempted costs a 4 ms tick)."""
    runs = [engine_figures(cards, frames, cycle_s, folder / f"run{i}") for i in range(repeats)]
    best: dict[str, float] = {}
    for key in ("live", "nonlinear", "bare"):
        for q in (50, 99):
            best[f"{key} p{q}"] = min(float(np.percentile(r[key], q)) for r in runs)
    best["realtime_x"] = max(r["realtime_x"] for r in runs)
    return best


def larger_model(demo_cards: dict[str, Any], folder: Path, repeats: int = 3) -> None:
    """The x29like's figures (43-state pitch model) against the demo's, both measured here,
    the best of ``repeats`` runs each."""
    cards = testpoint_cards(*X29LIKE)
    x29 = least_disturbed(cards, *demo_frames("x29like"), folder / "x29like", repeats)
    demo = least_disturbed(demo_cards, *demo_frames(), folder / "demo", repeats)
    orders = ", ".join(f"{axis} {c.model.order}" for axis, c in cards.items())
    print()
    header(
        "demo",
        f"x29like test point {X29LIKE[1]}: {orders} states, against the demo's 21 and 4; "
        f"best of {repeats} runs each",
    )
    labels = {
        "live": "per-frame latency",
        "nonlinear": "with the nonlinear prediction",
        "bare": "models' bare arithmetic",
    }
    for key, label in labels.items():
        for q in (50, 99):
            name = f"{key} p{q}"
            row(f"x29like {label} p{q} (us) vs the demo's", x29[name], demo[name], digits=1)
    row("x29like replay, multiples of real time vs the demo's", x29["realtime_x"],
        demo["realtime_x"], digits=0, higher_is_better=True)  # fmt: skip


def closed_loop_rows(loops: dict[str, tuple[float, float]]) -> None:
    for name, (compiled_ms, python_ms) in loops.items():
        row(f"nonlinear closed loop ({name}): ms a frame compiled vs Python", compiled_ms,
            python_ms, digits=3)  # fmt: skip


def main(soak: bool = True) -> None:
    loops = {name: closed_loop_ms(name) for name in ("demo", "x29like")}
    folder = Path(tempfile.mkdtemp(prefix="overplot-bench-"))
    text = resources.files("overplot").joinpath("cards/demo.toml").read_text()
    build_bank([p for p in parse_cards(text) if p.name == TESTPOINT], folder / "bank")
    cards = ModelBank(folder / "bank").cards(TESTPOINT)
    frames, cycle_s = demo_frames()
    figures = engine_figures(cards, frames, cycle_s, folder)
    live, bare_us, nonlinear_us = figures["live"], figures["bare"], figures["nonlinear"]
    realtime_x, loop_x = figures["realtime_x"], figures["loop_x"]
    if not soak:
        header(
            "baseline",
            f"demo test point {TESTPOINT}: longitudinal 21 states (stick), "
            f"lateral 4 states (surfaces), 40 Hz, recorder on",
        )
        for q in (50, 99):
            row(f"per-frame latency p{q} (us) vs the models' bare arithmetic",
                float(np.percentile(live, q)), float(np.percentile(bare_us, q)),
                digits=1)  # fmt: skip
        closed_loop_rows(loops)
        row("replay, multiples of real time vs iterating the frames alone", realtime_x, loop_x,
            digits=0, higher_is_better=True)  # fmt: skip
        larger_model(cards, folder)
        return

    # Soak: two simulated hours through the live path, as fast as possible.
    engine = Engine(
        ComparisonSession(cards), recorder=Recorder(folder / "soak", meta={}), keep_all=False
    )
    cycles = int(SOAK_S / cycle_s)
    rss_10min = float("nan")
    soak_start = time.perf_counter()
    for cycle in range(cycles):
        for frame in shifted(frames, cycle * cycle_s):
            engine.feed(frame)
        if cycle == 0:
            engine.initialize()
        if rss_10min != rss_10min and (cycle + 1) * cycle_s >= 600.0:
            rss_10min = rss_mb()
    rss_2h = rss_mb()
    soak_s = time.perf_counter() - soak_start
    maneuvers = len(engine.session.finished)
    engine.finish()
    bank = ModelBank(folder / "bank")
    held_soak = live_soak(bank, folder / "held", pedal_in=HELD_PEDAL_IN)
    quiet_soak = live_soak(bank, folder / "quiet", pedal_in=0.0)

    header(
        "baseline",
        f"demo test point {TESTPOINT}: longitudinal 21 states (stick), "
        f"lateral 4 states (surfaces), 40 Hz, recorder on",
    )
    row(
        "per-frame latency p50 (us) vs the models' bare arithmetic",
        float(np.percentile(live, 50)),
        float(np.percentile(bare_us, 50)),
        digits=1,
    )
    row(
        "per-frame latency p99 (us) vs the same",
        float(np.percentile(live, 99)),
        float(np.percentile(bare_us, 99)),
        digits=1,
    )
    row(
        "with the nonlinear prediction: per-frame p50 (us) vs linear only",
        float(np.percentile(nonlinear_us, 50)),
        float(np.percentile(live, 50)),
        digits=1,
    )
    row(
        "with the nonlinear prediction: per-frame p99 (us) vs linear only",
        float(np.percentile(nonlinear_us, 99)),
        float(np.percentile(live, 99)),
        digits=1,
    )
    closed_loop_rows(loops)
    row(
        "replay, multiples of real time vs iterating the frames alone",
        realtime_x,
        loop_x,
        digits=0,
        higher_is_better=True,
    )
    row(
        f"soak: RSS after 2 h (MB) vs after 10 min ({maneuvers} maneuvers)",
        rss_2h,
        rss_10min,
        digits=1,
    )
    row(
        f"soak, pedal held: RSS after 2 h (MB) vs 10 min ({held_soak['too_long']:.0f} too long)",
        held_soak["rss_2h"],
        held_soak["rss_10min"],
        digits=1,
    )
    row(
        "soak, quiet flight: RSS after 2 h (MB) vs after 10 min",
        quiet_soak["rss_2h"],
        quiet_soak["rss_10min"],
        digits=1,
    )
    print(
        f"\nsoak: {SOAK_S / 3600:.0f} simulated hours in {soak_s:.0f} s "
        f"({SOAK_S / soak_s:.0f}x real time); RSS change {100 * (rss_2h / rss_10min - 1):+.1f} %"
    )
    for name, soaked in (("pedal held", held_soak), ("quiet flight", quiet_soak)):
        print(
            f"soak, live session, {name}: {soaked['wall_s']:.0f} s "
            f"({SOAK_S / soaked['wall_s']:.0f}x real time); RSS change "
            f"{100 * (soaked['rss_2h'] / soaked['rss_10min'] - 1):+.1f} %; "
            f"{soaked['maneuvers']:.0f} maneuvers; at most {soaked['most_frames']:.0f} "
            f"paired frames held (maximum maneuver {MAX_MANEUVER_S:g} s)"
        )
    print("targets: p99 <= 1000 us; replay >= 200x real time; RSS change within 10 %")
    larger_model(cards, folder)


if __name__ == "__main__":
    main(soak="--no-soak" not in sys.argv[1:])
