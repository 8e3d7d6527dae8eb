"""``overplot demo``: the whole method, end to end, on a demonstration aircraft.

The simulator flies the demo aircraft (one elevator, a 21-state pitch model) or, with
``--aircraft x29like``, the three-effector demonstrator (canard, flaperon, strake flap, a
43-state pitch model): ``x29-fig6`` then ``x29-fig7``, repeating, at the aircraft's first test
point (``DEMO_AIRCRAFT``); its model bank is built on first run and cached; the engine
initializes when the aircraft is trimmed, as the engineer on console would, then predicts
(linear and nonlinear), pairs, detects and scores every frame, records everything, and prints
a hard copy of every maneuver as it ends. Headless, it leaves the recording, the hard copies
and a metrics JSON in the output folder, named after the run's session
(``report.session_name``: a second run in the same folder adds its files beside the first's,
replacing none); live, the display serves the same session to any browser.
"""

from __future__ import annotations

import json
import math
import sys
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rich.console import Console

from overplot.bank.bank import ModelBank
from overplot.bank.cache import DEMO_CARDS, DEMO_TESTPOINT, demo_bank
from overplot.channels import Schema
from overplot.compare.replay import ManeuverResult, replay
from overplot.errors import ModelError, UnknownNameError
from overplot.paths import claim_folder, write_file
from overplot.pool import DataPool
from overplot.record import MetaEntry, Recorder
from overplot.report import from_result, hard_copy_name, session_name, write_hard_copy
from overplot.sim.pilot import demo_sequence
from overplot.sim.run import aircraft_channels, fly
from overplot.sim.sinks import telemetry_frame
from overplot.telemetry.frame import Frame

console = Console(width=None if sys.stdout.isatty() else 120)


@dataclass(frozen=True)
class DemoAircraft:
    """An aircraft the demo flies: its name, the package's card file, the test point flown."""

    name: str
    cards: str
    testpoint: str

    @property
    def schema(self) -> Schema:
        """Its telemetry: the standard channels of its own surfaces."""
        return Schema.of(aircraft_channels(self.name))


DEMO_AIRCRAFT = {
    "demo": DemoAircraft("demo", DEMO_CARDS, DEMO_TESTPOINT),
    "x29like": DemoAircraft("x29like", "cards/x29like.toml", "X29-TP1-600FPS-H10K"),
}


def demo_aircraft(name: str) -> DemoAircraft:
    """The demo's aircraft of that name (an ``UnknownNameError`` naming those there are)."""
    try:
        return DEMO_AIRCRAFT[name]
    except KeyError:
        raise UnknownNameError(f"the demo flies {', '.join(DEMO_AIRCRAFT)}, not {name!r}") from None


def run_demo(
    *,
    headless: bool,
    duration_s: float | None,
    out_dir: str,
    port: int,
    realtime: bool | None = None,
    aircraft: str = "demo",
) -> None:
    """Headless: fly ``duration_s`` (60 s by default) of ``aircraft`` (a name of
    ``DEMO_AIRCRAFT``) and leave the files; live: serve the display until Ctrl-C, or for
    ``duration_s`` when given."""
    flown = demo_aircraft(aircraft)
    if headless and duration_s is None:
        duration_s = 60.0
    if duration_s is not None and not (math.isfinite(duration_s) and duration_s > 0):
        raise ModelError(f"--duration must be a positive number of seconds, got {duration_s}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    bank_folder = demo_bank(cards=flown.cards)
    if not headless:
        run_live_demo(
            bank_folder=bank_folder, duration_s=duration_s, out=out, port=port, aircraft=flown
        )
        return
    assert duration_s is not None
    run_headless_demo(
        bank_folder=bank_folder,
        duration_s=duration_s,
        out=out,
        realtime=bool(realtime),
        aircraft=flown,
    )


def fly_into(
    pool: DataPool[Frame],
    *,
    duration_s: float | None,
    stop: threading.Event,
    realtime: bool = True,
    aircraft: DemoAircraft = DEMO_AIRCRAFT["demo"],
) -> None:
    """The simulator as the aircraft: the demo's sequence in real time, again and again
    (or for ``duration_s``), its telemetry published into the data pool. Each repetition has
    noise and tremor of its own (its own seed): a repeated maneuver is a new sample of the
    instruments, as in flight, not the same digits again."""
    cycle_s = demo_sequence(34.0).duration_s
    t0 = 0.0
    repetition = 0
    schema = aircraft.schema

    def publish(t_s: float, values: dict[str, float]) -> None:
        pool.publish(telemetry_frame(t_s, values, schema=schema))

    try:
        while not stop.is_set() and (duration_s is None or t0 < duration_s):
            length = cycle_s if duration_s is None else min(cycle_s, duration_s - t0)
            fly(
                demo_sequence(length),
                aircraft=aircraft.name,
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


def run_live_demo(
    *,
    bank_folder: Path,
    duration_s: float | None,
    out: Path,
    port: int,
    aircraft: DemoAircraft = DEMO_AIRCRAFT["demo"],
) -> None:
    """The simulator in a thread, the display in the main thread until Ctrl-C (or the
    duration), auto-initializing as the engineer would, a hard copy per maneuver."""
    from overplot.server.run import serve

    pool: DataPool[Frame] = DataPool()
    stop = threading.Event()
    flying = threading.Thread(
        target=fly_into,
        args=(pool,),
        kwargs={"duration_s": duration_s, "stop": stop, "aircraft": aircraft},
        name="overplot-simulator",
        daemon=True,
    )
    console.print(
        f"[bold]overplot demo[/]: the simulator flies {aircraft.name}, x29-fig6 then "
        f"x29-fig7, repeating, at {aircraft.testpoint}; hard copies go to {out / 'reports'}"
    )
    flying.start()
    try:
        serve(
            bank=ModelBank(bank_folder),
            frames=pool,
            port=port,
            auto_initialize=True,
            testpoint=aircraft.testpoint,
            report_dir=out / "reports",
            record_dir=out / "recordings",
            announce=console.print,
            stop=stop,
        )
    finally:
        stop.set()
        flying.join(timeout=5)


def run_headless_demo(
    *,
    bank_folder: Path,
    duration_s: float,
    out: Path,
    realtime: bool,
    aircraft: DemoAircraft = DEMO_AIRCRAFT["demo"],
) -> dict[str, Any]:
    """Fly, compare, record and print without a display; returns the metrics document. The
    flight goes through ``replay``, the engine's one path, paced in real time or not."""
    testpoint = aircraft.testpoint
    cards = ModelBank(bank_folder).cards(testpoint)
    folder = claim_folder(out, session_name(testpoint))  # as serve names a recording
    session = folder.name
    recorder = Recorder(folder, meta=MetaEntry(source="overplot demo", testpoint=testpoint))
    printed: list[Path] = []

    def hard_copy(result: ManeuverResult) -> None:
        record = from_result(result)
        wanted = out / hard_copy_name(session, record.number)
        printed.append(write_hard_copy(record, wanted, replace=False))
        console.print(
            f"maneuver {record.number} ({record.t_start:.1f}-{record.t_end:.1f} s) -> {printed[-1]}"
        )

    console.print(
        f"[bold]overplot demo[/] (headless): {duration_s:g} s of {aircraft.name}'s flight at "
        f"{testpoint}, models from {bank_folder}"
    )
    flight = fly(demo_sequence(duration_s), aircraft=aircraft.name)
    schema = aircraft.schema
    frames = [telemetry_frame(t, values, schema=schema) for t, values in flight.frames]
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
