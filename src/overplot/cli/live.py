"""``overplot demo`` and ``overplot serve``: the live display, with the demo's own aircraft or
with a real telemetry stream."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from overplot.cli.app import MaxManeuverOpt, app, non_negative, valid_port
from overplot.compare.maneuver import MAX_MANEUVER_S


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
) -> None:
    """Fly the demonstration aircraft and overplot prediction against flight, live or headless.

    Live: the page's URL and the operator token are printed; Ctrl-C stops. --headless leaves
    the recording, a hard copy per maneuver and the metrics JSON in --out, each named by
    the session (its UTC start and test point)."""
    from overplot.cli.demo_run import run_demo

    run_demo(headless=headless, duration_s=duration, out_dir=out, port=port, realtime=realtime)


@app.command()
def serve(
    models: Annotated[
        Path | None, typer.Option(help="The model bank (default: the demo's, built once).")
    ] = None,
    udp: Annotated[
        int | None,
        typer.Option(help="Receive overplot datagrams on this port.", callback=valid_port),
    ] = None,
    ch10_udp: Annotated[
        int | None,
        typer.Option(
            "--ch10-udp", help="Receive Chapter 10 over UDP on this port.", callback=valid_port
        ),
    ] = None,
    replay: Annotated[
        Path | None,
        typer.Option(
            help="Play a flight file as the telemetry: .csv, .parquet/.pq, .mat or .ch10/.c10."
        ),
    ] = None,
    speed: Annotated[
        float,
        typer.Option(
            help="--replay: 1 real time, X times real time, 0 as fast as possible.",
            callback=non_negative,
        ),
    ] = 1.0,
    channel_map: Annotated[
        Path | None,
        typer.Option(
            "--map",
            help="Parameters -> channels, TOML: the --replay file's, the --ch10-udp stream's "
            "TMATS measurements.",
        ),
    ] = None,
    host: Annotated[str, typer.Option(help="Address to serve on.")] = "127.0.0.1",
    port: Annotated[int, typer.Option(help="Port of the web display.", callback=valid_port)] = 8040,
    testpoint: Annotated[str | None, typer.Option(help="The test point selected at start.")] = None,
    reports: Annotated[Path, typer.Option(help="Folder of the hard copies.")] = Path("out/reports"),
    record: Annotated[Path | None, typer.Option(help="Record the sessions to this folder.")] = None,
    token: Annotated[
        str | None,
        typer.Option(help="The operator token (else $OVERPLOT_OPERATOR_TOKEN, else generated)."),
    ] = None,
    max_maneuver: MaxManeuverOpt = MAX_MANEUVER_S,
) -> None:
    """Serve the control-room display: telemetry in, live overplots in every browser.

    Anyone may watch; the operator (with the token) selects the test point, initializes and
    halts."""
    from functools import partial

    from overplot.bank.bank import ModelBank
    from overplot.compare.replay import make_session
    from overplot.server.run import demo_bank
    from overplot.server.run import serve as run_server
    from overplot.telemetry.channel_map import ChannelMap

    cmap = ChannelMap.load(channel_map) if channel_map is not None else None  # before serving
    bank = ModelBank(models) if models is not None else demo_bank()
    run_server(
        bank=bank,
        host=host,
        port=port,
        udp_port=udp,
        ch10_udp_port=ch10_udp,
        channel_map=cmap,
        replay_path=replay,
        replay_speed=speed,
        operator_token=token,
        report_dir=reports,
        testpoint=testpoint,
        record_dir=record,
        make_session=partial(make_session, max_maneuver_s=max_maneuver),
        announce=typer.echo,
    )
