"""``overplot demo`` and ``overplot serve``: the live display, with the demo's own aircraft or
with a real telemetry stream, or (``--bus``) an engine's stream; and the options ``serve``
and ``engine`` share."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from overplot.cli.app import MaxManeuverOpt, app, fail, non_negative, valid_port
from overplot.compare.maneuver import MAX_MANEUVER_S

if TYPE_CHECKING:
    from overplot.server.live_options import LiveRun


@app.command()
def demo(
    headless: bool = typer.Option(False, help="Run without the browser display."),
    duration: float | None = typer.Option(
        None,
        "--duration",
        help="Seconds of flight (s): headless 60 by default; live until Ctrl-C.",
        callback=non_negative,
    ),
    realtime: bool = typer.Option(
        False, help="Headless: pace the flight in real time (default: as fast as possible)."
    ),
    out: str = typer.Option("out/demo", help="Folder for recordings, hard copies and metrics."),
    port: int = typer.Option(
        8040, help="Port of the web display on 127.0.0.1.", callback=valid_port
    ),
    aircraft: str = typer.Option(
        "demo",
        help="demo (one elevator, a 21-state pitch model) or x29like (canard, flaperon and "
        "strake flap, 43 states).",
    ),
) -> None:
    """Fly the demonstration aircraft and overplot prediction against flight, live or headless.

    Live: the page's URL and the operator token are printed; Ctrl-C stops. --headless leaves
    the recording, a hard copy per maneuver and the metrics JSON in --out, each named by
    the session (its UTC start and test point)."""
    from overplot.cli.demo_run import run_demo

    run_demo(
        headless=headless,
        duration_s=duration,
        out_dir=out,
        port=port,
        realtime=realtime,
        aircraft=aircraft,
    )


ModelsOpt = Annotated[
    Path | None, typer.Option(help="The model bank (default: the demo's, built once).")
]
UdpOpt = Annotated[
    int | None, typer.Option(help="Receive overplot datagrams on this port.", callback=valid_port)
]
Ch10UdpOpt = Annotated[
    int | None,
    typer.Option(
        "--ch10-udp", help="Receive Chapter 10 over UDP on this port.", callback=valid_port
    ),
]
ReplayOpt = Annotated[
    Path | None,
    typer.Option(
        help="Play a flight file as the telemetry: .csv, .parquet/.pq, .mat or .ch10/.c10."
    ),
]
SpeedOpt = Annotated[
    float,
    typer.Option(
        help="--replay: 1 real time, X times real time, 0 as fast as possible.",
        callback=non_negative,
    ),
]
MapOpt = Annotated[
    Path | None,
    typer.Option(
        "--map",
        help="Parameters -> channels, TOML: the --replay file's, the --ch10-udp stream's "
        "TMATS measurements.",
    ),
]
TestpointOpt = Annotated[str | None, typer.Option(help="The test point selected at start.")]
ReportsOpt = Annotated[Path, typer.Option(help="Folder of the hard copies.")]
NoReportsOpt = Annotated[
    bool,
    typer.Option(
        "--no-reports",
        help="Print no hard copies: no PDF is written (the quick looks are still shown).",
    ),
]
RecordOpt = Annotated[Path | None, typer.Option(help="Record the sessions to this folder.")]
TokenOpt = Annotated[
    str | None,
    typer.Option(help="The operator token (else $OVERPLOT_OPERATOR_TOKEN, else generated)."),
]
EngineerTokenOpt = Annotated[
    str | None,
    typer.Option(
        help="The engineers' token, for markers (else $OVERPLOT_ENGINEER_TOKEN, else "
        "generated); the operator's counts too."
    ),
]


def live_setup(
    models: Path | None,
    max_maneuver_s: float,
    *,
    host: str,
    udp: int | None,
    ch10_udp: int | None,
    replay: Path | None,
    speed: float,
    channel_map: Path | None,
    token: str | None,
    engineer_token: str | None,
    reports: Path,
    no_reports: bool,
    testpoint: str | None,
    record: Path | None,
) -> LiveRun:
    """What ``serve`` and ``engine`` run from their shared flags: the bank, the telemetry
    (its channel map read before anything is served), the tokens, the hard copies, the
    session's options (``server.live_options.LiveRun``)."""
    from functools import partial

    from overplot.bank.bank import ModelBank
    from overplot.compare.replay import make_session
    from overplot.server.run import demo_bank
    from overplot.telemetry.channel_map import ChannelMap
    from overplot.telemetry.sources import TelemetryIn

    cmap = ChannelMap.load(channel_map) if channel_map is not None else None
    telemetry = TelemetryIn(host=host, udp_port=udp, ch10_udp_port=ch10_udp, channel_map=cmap,
                            replay_path=replay, replay_speed=speed)  # fmt: skip
    bank = ModelBank(models) if models is not None else demo_bank()
    return {
        "bank": bank,
        "telemetry": telemetry,
        "operator_token": token,
        "engineer_token": engineer_token,
        "report_dir": reports,
        "hard_copies": not no_reports,
        "testpoint": testpoint,
        "record_dir": record,
        "make_session": partial(make_session, max_maneuver_s=max_maneuver_s),
        "announce": typer.echo,
    }


@app.command()
def serve(
    models: ModelsOpt = None,
    udp: UdpOpt = None,
    ch10_udp: Ch10UdpOpt = None,
    replay: ReplayOpt = None,
    speed: SpeedOpt = 1.0,
    channel_map: MapOpt = None,
    host: Annotated[str, typer.Option(help="Address to serve on.")] = "127.0.0.1",
    port: Annotated[int, typer.Option(help="Port of the web display.", callback=valid_port)] = 8040,
    testpoint: TestpointOpt = None,
    reports: ReportsOpt = Path("out/reports"),
    record: RecordOpt = None,
    token: TokenOpt = None,
    engineer_token: EngineerTokenOpt = None,
    max_maneuver: MaxManeuverOpt = MAX_MANEUVER_S,
    no_reports: NoReportsOpt = False,
    bus: Annotated[
        str | None,
        typer.Option(
            help="Display the stream of an 'overplot engine' on this bus (nats://HOST:PORT) "
            "instead of running an engine here."
        ),
    ] = None,
    stream: Annotated[
        list[str] | None,
        typer.Option(
            help="--bus: an engine's stream; repeat it for several (the page then has a "
            "selector); none, or '*': every stream on the bus, and those that appear."
        ),
    ] = None,
) -> None:
    """Serve the control-room display: telemetry in, live overplots in every browser.

    Anyone may watch; the operator (with the token) selects the test point, initializes and
    halts. With --bus the display follows an engine's stream (or several, one engine each)
    and the operator's actions go to that engine, which checks the token."""
    if bus is not None:
        engine_only = {"--udp": udp, "--ch10-udp": ch10_udp, "--replay": replay,
                       "--map": channel_map, "--testpoint": testpoint, "--record": record,
                       "--token": token, "--engineer-token": engineer_token,
                       "--models": models, "--no-reports": no_reports or None}  # fmt: skip
        given = [flag for flag, value in engine_only.items() if value is not None]
        if given:
            fail(f"serve --bus displays an engine's stream: {', '.join(given)} are the engine's")
        from overplot.bus.subjects import check_stream
        from overplot.server.bus_display import serve_bus
        from overplot.server.bus_streams import EVERY, serve_streams

        names = list(dict.fromkeys(stream or [EVERY]))
        names = [name if name == EVERY else check_stream(name) for name in names]
        if len(names) == 1 and names[0] != EVERY:
            serve_bus(url=bus, stream=names[0], host=host, port=port,
                      report_dir=reports, announce=typer.echo)  # fmt: skip
        else:
            serve_streams(url=bus, streams=names, host=host, port=port,
                          report_dir=reports, announce=typer.echo)  # fmt: skip
        return
    from overplot.server.run import serve as run_server

    run = live_setup(
        models, max_maneuver, host=host, udp=udp, ch10_udp=ch10_udp, replay=replay,
        speed=speed, channel_map=channel_map, token=token, engineer_token=engineer_token,
        reports=reports, no_reports=no_reports, testpoint=testpoint, record=record,
    )  # fmt: skip
    run_server(host=host, port=port, **run)
