"""``overplot sim``: fly a scripted maneuver with the simulator, at the script's condition, one
asked for, or a test point's, and send out its telemetry."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from overplot.cli.app import MachOpt, OptionalAltOpt, VtOpt, app, fail, positive

if TYPE_CHECKING:
    from overplot.aircraft.model import FlightCondition


def _condition(
    aircraft: str | None,
    vt: float | None,
    mach: float | None,
    alt: float | None,
    models: Path | None,
    testpoint: str | None,
) -> tuple[str, FlightCondition | None]:
    """The aircraft to fly and the condition asked for (None: the script's own)."""
    from overplot.aircraft.model import FlightCondition

    if vt is not None and mach is not None:
        fail("give --vt FPS or --mach M, not both")
    if (models is None) != (testpoint is None):
        fail("a test point needs both --models DIR and --testpoint NAME")
    if models is not None and testpoint is not None:
        if vt is not None or mach is not None or alt is not None:
            fail("--testpoint flies its card's condition: give it or --vt/--mach/--alt, not both")
        from overplot.analysis.airframe import card_condition
        from overplot.bank.bank import ModelBank

        try:
            card = next(iter(ModelBank(models).cards(testpoint).values()))
        except KeyError as exc:
            fail(str(exc.args[0]))
        own = card.provenance.get("aircraft", "")
        if aircraft is not None and aircraft != own:
            fail(f"test point {testpoint!r} is for {own!r}, not {aircraft!r}")
        return own, card_condition(card)
    if vt is None and mach is None and alt is None:
        return aircraft or "demo", None
    if vt is None and mach is None:
        fail("--alt needs a speed: --vt FPS or --mach M")
    if alt is None:
        fail("--vt and --mach need an altitude: --alt FT")
    return aircraft or "demo", FlightCondition(alt_ft=alt, vt_fps=vt, mach=mach)


@app.command()
def sim(
    aircraft: Annotated[
        str | None,
        typer.Option(help="The aircraft to fly: demo (the default), x29like or jsbsim:NAME."),
    ] = None,
    script: Annotated[
        str,
        typer.Option(
            help="x29-fig6, x29-fig7, pitch-3211, pitch-sweep, lateral-doublets, short-raps, "
            "long-rap, held-pedal, x29-demo."
        ),
    ] = "x29-fig6",
    vt: VtOpt = None,
    mach: MachOpt = None,
    alt: OptionalAltOpt = None,
    models: Annotated[
        Path | None,
        typer.Option(help="A model bank: fly its --testpoint's aircraft and condition."),
    ] = None,
    testpoint: Annotated[str | None, typer.Option(help="The test point to fly.")] = None,
    rate_hz: Annotated[
        float | None,
        typer.Option(
            "--rate-hz",
            callback=positive,
            help="Frames a second (40; another rate for a jsbsim: aircraft only).",
        ),
    ] = None,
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
    campaign: Annotated[
        bool,
        typer.Option(
            help="Fly the demo campaign's test points into the folder --out: flights, "
            "cards.toml and campaign.toml (docs/campaign.md)."
        ),
    ] = False,
) -> None:
    """Fly a scripted maneuver with the nonlinear simulator and send out its telemetry.

    At the script's condition, or --vt/--mach with --alt, or a model bank's --testpoint."""
    if campaign:
        if out is None or udp or ch10_udp or inputs:
            fail("--campaign flies its own test points into a folder: give --out DIR alone")
        _campaign(out, fast=fast, seed=seed, noise=noise)
        return
    from overplot.channels import Schema
    from overplot.sim.pilot import script as named_script
    from overplot.sim.run import aircraft_channels, fly, frame_period_s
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
    flown, condition = _condition(aircraft, vt, mach, alt, models, testpoint)
    dt_s = frame_period_s(flown, rate_hz)  # known before a file is opened (an FCS's own rate)
    try:
        sinks = TelemetrySinks(
            Schema.of(aircraft_channels(flown)),
            frame_rate_hz=1.0 / dt_s,
            out=out,
            udp=udp,
            ch10_udp=ch10_udp,
        )
    except ValueError as exc:  # a bad HOST:PORT
        fail(str(exc))
    try:
        flight = fly(
            plan,
            aircraft=flown,
            condition=condition,
            rate_hz=1.0 / dt_s,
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


def _campaign(out: Path, *, fast: bool, seed: int, noise: bool) -> None:
    """``sim --campaign``: the demo campaign's flights, a progress bar over its test points."""
    from rich.progress import Progress

    from overplot.sim.campaign import CampaignPoint, campaign_points, fly_campaign

    points = campaign_points()
    with Progress(transient=False) as progress:
        task = progress.add_task("flying test points", total=len(points))

        def done(point: CampaignPoint, reason: str | None) -> None:
            if reason is not None:  # cannot trim (the residual is in the reason), or diverged
                progress.console.print(f"left out {point.name}: {reason}")
            progress.advance(task)

        flights = fly_campaign(out, points=points, fast=fast, seed=seed, instrumented=noise,
                               on_point=done)  # fmt: skip
    typer.echo(
        f"{len(flights.flights)} test points flown ({len(flights.left_out)} left out), "
        f"{len(flights.next_points)} planned next -> {flights.campaign_file}"
    )
