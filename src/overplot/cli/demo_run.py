"""``overplot demo``: the whole method, end to end, on the demonstration aircraft.

The simulator flies the X-29-like demonstrator (``x29-fig6`` then ``x29-fig7``, repeating);
the demo's model bank is built on first run and cached; the engine initializes when the
aircraft is trimmed, as the engineer on console would, then predicts (linear and nonlinear),
pairs, detects and scores every frame, records everything, and prints a hard copy of every
maneuver as it ends. Headless, it leaves the recording, the hard copies and a metrics JSON in
the output folder, named after the run's session (``report.session_name``: a second run in
the same folder adds its files beside the first's, replacing none); live, the display serves
the same session to any browser.
"""

from __future__ import annotations

import json
import math
import sys
import threading
from pathlib import Path
from typing import Any

from rich.console import Console

from overplot.bank.bank import ModelBank
from overplot.bank.cache import DEMO_TESTPOINT, demo_bank
from overplot.compare.replay import ManeuverResult, replay
from overplot.errors import ModelError
from overplot.paths import claim_folder, write_file
from overplot.pool import DataPool
from overplot.record import MetaEntry, Recorder
from overplot.report import from_result, hard_copy_name, session_name, write_hard_copy
from overplot.sim.pilot import demo_sequence
from overplot.sim.run import fly
from overplot.sim.sinks import telemetry_frame
from overplot.telemetry.frame import Frame

console = Console(width=None if sys.stdout.isatty() else 120)


def run_demo(
    *,
    headless: bool,
    duration_s: float | None,
    out_dir: str,
    port: int,
    realtime: bool | None = None,
) -> None:
    """Headless: fly ``duration_s`` (60 s by default) and leave the files; live: serve the
    display until Ctrl-C, or for ``duration_s`` when given."""
    if headless and duration_s is None:
        duration_s = 60.0
    if duration_s is not None and not (math.isfinite(duration_s) and duration_s > 0):
        raise ModelError(f"--duration must be a positive number of seconds, got {duration_s}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    bank_folder = demo_bank()
    if not headless:
        run_live_demo(bank_folder=bank_folder, duration_s=duration_s, out=out, port=port)
        return
    assert duration_s is not None
    run_headless_demo(
        bank_folder=bank_folder, duration_s=duration_s, out=out, realtime=bool(realtime)
    )


def fly_into(
    pool: DataPool[Frame],
    *,
    duration_s: float | None,
    stop: threading.Event,
    realtime: bool = True,
) -> None:
    """The simulator as the aircraft: the demo's sequence in real time, again and again
    (or for ``duration_s``), its telemetry published into the data pool. Each repetition has
    noise and tremor of its own (its own seed): a repeated maneuver is a new sample of the
    instruments, as in flight, not the same digits again."""
    cycle_s = demo_sequence(34.0).duration_s
    t0 = 0.0
    repetition = 0

    def publish(t_s: float, values: dict[str, float]) -> None:
        pool.publish(telemetry_frame(t_s, values))

    try:
        while not stop.is_set() and (duration_s is None or t0 < duration_s):
            length = cycle_s if duration_s is None else min(cycle_s, duration_s - t0)
            fly(
                demo_sequence(length),
                seed=repetition,
                on_frame=publish,
                realtime=realtime,
                t_offset_s=t0,
                stop=stop,
            )
            t0 += length
            repetition += 1
    finally:
        stop.set()  # the flight is over: so is the display


def run_live_demo(*, bank_folder: Path, duration_s: float | None, out: Path, port: int) -> None:
    """The simulator in a thread, the display in the main thread until Ctrl-C (or the
    duration), auto-initializing as the engineer would, a hard copy per maneuver."""
    from overplot.server.run import serve

    pool: DataPool[Frame] = DataPool()
    stop = threading.Event()
    flying = threading.Thread(
        target=fly_into,
        args=(pool,),
        kwargs={"duration_s": duration_s, "stop": stop},
        name="overplot-simulator",
        daemon=True,
    )
    console.print(
        f"[bold]overplot demo[/]: the simulator flies x29-fig6 then x29-fig7, "
        f"repeating, at {DEMO_TESTPOINT}; hard copies go to {out / 'reports'}"
    )
    flying.start()
    try:
        serve(
            bank=ModelBank(bank_folder),
            frames=pool,
            port=port,
            auto_initialize=True,
            testpoint=DEMO_TESTPOINT,
            report_dir=out / "reports",
            record_dir=out / "recordings",
            announce=console.print,
            stop=stop,
        )
    finally:
        stop.set()
        flying.join(timeout=5)


def run_headless_demo(
    *, bank_folder: Path, duration_s: float, out: Path, realtime: bool
) -> dict[str, Any]:
    """Fly, compare, record and print without a display; returns the metrics document. The
    flight goes through ``replay``, the engine's one path, paced in real time or not."""
    cards = ModelBank(bank_folder).cards(DEMO_TESTPOINT)
    folder = claim_folder(out, session_name(DEMO_TESTPOINT))  # as serve names a recording
    session = folder.name
    recorder = Recorder(folder, meta=MetaEntry(source="overplot demo", testpoint=DEMO_TESTPOINT))
    printed: list[Path] = []

    def hard_copy(result: ManeuverResult) -> None:
        record = from_result(result)
        wanted = out / hard_copy_name(session, record.number)
        printed.append(write_hard_copy(record, wanted, replace=False))
        console.print(
            f"maneuver {record.number} ({record.t_start:.1f}-{record.t_end:.1f} s) -> {printed[-1]}"
        )

    console.print(
        f"[bold]overplot demo[/] (headless): {duration_s:g} s of flight at "
        f"{DEMO_TESTPOINT}, models from {bank_folder}"
    )
    flight = fly(demo_sequence(duration_s))
    frames = [telemetry_frame(t, values) for t, values in flight.frames]
    run = replay(
        frames, cards, speed=1.0 if realtime else 0.0, recorder=recorder, on_maneuver=hard_copy
    )
    document = json.dumps(run.metrics, indent=1) + "\n"
    metrics_path = write_file(
        out / f"{session}-metrics.json",
        lambda partial: partial.write_text(document, encoding="utf-8"),
        replace=False,
    )
    from overplot.cli.tables import replay_summary

    replay_summary(run.metrics)
    console.print(
        f"recording: {folder}; metrics: {metrics_path}; hard copies: {len(printed)} in {out}"
    )
    return run.metrics
