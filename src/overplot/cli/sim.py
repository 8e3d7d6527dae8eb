"""``overplot sim``: fly a scripted maneuver with the simulator and send out its telemetry."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from overplot.cli.app import app, fail


@app.command()
def sim(
    aircraft: Annotated[str, typer.Option(help="The aircraft to fly (demo).")] = "demo",
    script: Annotated[
        str,
        typer.Option(help="x29-fig6, x29-fig7, pitch-3211, pitch-sweep, held-pedal, x29-demo."),
    ] = "x29-fig6",
    udp: Annotated[str | None, typer.Option(help="Stream overplot datagrams to HOST:PORT.")] = None,
    ch10_udp: Annotated[
        str | None, typer.Option("--ch10-udp", help="Stream Chapter 10 over UDP to HOST:PORT.")
    ] = None,
    out: Annotated[
        Path | None,
        typer.Option(
            help="Write the telemetry: .csv, .parquet, .mat or .ch10; the truth beside it."
        ),
    ] = None,
    fast: Annotated[
        bool, typer.Option(help="As fast as possible, not paced in real time.")
    ] = False,
    seed: Annotated[int, typer.Option(help="Seed of the pilot's tremor and the sensor noise.")] = 0,
    noise: Annotated[
        bool, typer.Option(help="Instrumentation noise, bias, spikes and quantization.")
    ] = True,
    inputs: Annotated[
        Path | None,
        typer.Option(help="Fly a flight file's recorded pilot controls instead of a script."),
    ] = None,
    channel_map: Annotated[
        Path | None, typer.Option("--map", help="The --inputs file's parameters -> channels, TOML.")
    ] = None,
) -> None:
    """Fly a scripted maneuver with the nonlinear simulator and send out its telemetry."""
    from overplot.channels import Schema
    from overplot.sim.flight import TELEMETRY_CHANNELS
    from overplot.sim.pilot import script as named_script
    from overplot.sim.run import fly
    from overplot.sim.sinks import TelemetrySinks, truth_path, write_truth

    if out is None and udp is None and ch10_udp is None:
        fail("say where the telemetry goes: --out FILE, --udp HOST:PORT or --ch10-udp HOST:PORT")
    pilot = None
    if inputs is not None:  # the file's controls, for its duration (sim/recorded_pilot.py)
        from overplot.sim.recorded_pilot import RecordedPilot
        from overplot.telemetry.channel_map import ChannelMap

        pilot = RecordedPilot(inputs, ChannelMap.load(channel_map) if channel_map else None)
    try:
        plan = pilot.script if pilot is not None else named_script(script)
    except KeyError as exc:
        fail(str(exc.args[0]))
    if not aircraft.startswith("jsbsim:"):  # known before a file is opened (JSBSim flies its own)
        from overplot.fcs.demo import flight_control_system

        flight_control_system(aircraft)
    try:
        sinks = TelemetrySinks(
            Schema.of(TELEMETRY_CHANNELS), frame_rate_hz=40.0, out=out, udp=udp, ch10_udp=ch10_udp
        )
    except ValueError as exc:  # a bad HOST:PORT
        fail(str(exc))
    try:
        flight = fly(
            plan,
            aircraft=aircraft,
            seed=seed,
            instrumented=noise,
            realtime=not fast,
            on_frame=sinks.send,
            pilot=pilot,
        )
    finally:
        sinks.close()
    if out is not None:
        write_truth(truth_path(out), flight.truth)
    limits = ", ".join(
        f"{s['surface']} {s['kind']} {s['t_start']:.2f}-{s['t_end']:.2f} s"
        for s in flight.truth["limits"]
    )
    typer.echo(
        f"{plan.name}: {sinks.frames} frames, {plan.duration_s:g} s"
        + (f" -> {out} (truth: {truth_path(out)})" if out else "")
        + (f"; limits reached: {limits}" if limits else "; no limit reached")
    )
