"""``overplot engine``: the live session with no web display, publishing to a bus that any
number of ``overplot serve --bus`` display servers follow (docs/bus.md)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from overplot.bus.subjects import DEFAULT_STREAM, HISTORY_S
from overplot.cli.app import MaxManeuverOpt, app, fail, positive
from overplot.cli.live import (
    Ch10UdpOpt,
    EngineerTokenOpt,
    MapOpt,
    ModelsOpt,
    NoReportsOpt,
    RecordOpt,
    ReplayOpt,
    ReportsOpt,
    SpeedOpt,
    TestpointOpt,
    TokenOpt,
    UdpOpt,
    live_setup,
)
from overplot.compare.maneuver import MAX_MANEUVER_S


@app.command()
def engine(
    bus: Annotated[str, typer.Option(help="The bus to publish to: nats://HOST:PORT.")],
    stream: Annotated[
        str | None,
        typer.Option(
            help=f"The stream's name (default: the test point's aircraft, else {DEFAULT_STREAM})."
        ),
    ] = None,
    history_s: Annotated[
        float,
        typer.Option(
            "--history-s", help="How long the bus keeps the stream, s.", callback=positive
        ),
    ] = HISTORY_S,
    udp: UdpOpt = None,
    ch10_udp: Ch10UdpOpt = None,
    replay: ReplayOpt = None,
    speed: SpeedOpt = 1.0,
    channel_map: MapOpt = None,
    host: Annotated[str, typer.Option(help="Address the receivers listen on.")] = "127.0.0.1",
    models: ModelsOpt = None,
    testpoint: TestpointOpt = None,
    reports: ReportsOpt = Path("out/reports"),
    record: RecordOpt = None,
    token: TokenOpt = None,
    engineer_token: EngineerTokenOpt = None,
    max_maneuver: MaxManeuverOpt = MAX_MANEUVER_S,
    no_reports: NoReportsOpt = False,
) -> None:
    """Run the comparison engine on live telemetry and publish it to the bus.

    It records and prints as 'serve' does; the display servers ('serve --bus') show its
    stream, and the operator's actions from their pages come to it, refused without the
    token. Ctrl-C stops."""
    import asyncio

    from overplot.bus.subjects import check_stream
    from overplot.server.bus_engine import aircraft_of, run_engine

    if udp is None and ch10_udp is None and replay is None:
        fail("engine needs telemetry: --udp PORT, --ch10-udp PORT or --replay FILE")
    run = live_setup(
        models, max_maneuver, host=host, udp=udp, ch10_udp=ch10_udp, replay=replay,
        speed=speed, channel_map=channel_map, token=token, engineer_token=engineer_token,
        reports=reports, no_reports=no_reports, testpoint=testpoint, record=record,
    )  # fmt: skip
    if stream is None:
        stream = aircraft_of(run["bank"], testpoint) or DEFAULT_STREAM
    asyncio.run(run_engine(url=bus, stream=check_stream(stream), history_s=history_s, **run))
