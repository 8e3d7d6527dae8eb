"""``overplot replay`` and ``overplot report``: a recorded flight (a file, or a session the
bus still holds: ``--bus``) through the comparison engine, and hard copies of a recording's
maneuvers."""

from __future__ import annotations

import json
import re
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from overplot.cli.app import MaxManeuverOpt, app, fail, finite, non_negative
from overplot.compare.maneuver import MAX_MANEUVER_S

if TYPE_CHECKING:  # imported when the command runs, not when the CLI starts
    from overplot.bus.replay import BusSource
    from overplot.report import ManeuverRecord

# The forms of --since and --until, read by parse_when.
WHEN = "an ISO 8601 time (UTC unless it gives an offset), or back from now: -90s, -10m, -2h, -1d"
_RELATIVE = re.compile(r"^-(\d+(?:\.\d*)?)([smhd])$")
_UNIT_S = {"s": 1.0, "m": 60.0, "h": 3600.0, "d": 86400.0}


@app.command()
def replay(
    file: Annotated[
        Path | None,
        typer.Argument(help="Telemetry: .csv, .parquet/.pq, .mat or .ch10/.c10 (or --bus)."),
    ] = None,
    *,
    models: Annotated[Path, typer.Option(help="The model bank folder.")],
    testpoint: Annotated[str, typer.Option(help="The test point whose models to run.")],
    init_at: Annotated[
        float | None,
        typer.Option(
            help="Initialize at this source time, s (default: when first trimmed).",
            callback=finite,
        ),
    ] = None,
    report: Annotated[Path | None, typer.Option(help="Write the hard copy, PDF.")] = None,
    metrics_json: Annotated[
        Path | None, typer.Option("--metrics-json", help="Write the agreement metrics, JSON.")
    ] = None,
    record: Annotated[Path | None, typer.Option(help="Record the session to this folder.")] = None,
    speed: Annotated[
        float,
        typer.Option(
            help="0 as fast as possible, 1 real time, X times real time.", callback=non_negative
        ),
    ] = 0.0,
    channel_map: Annotated[
        Path | None, typer.Option("--map", help="The file's parameters -> channels, TOML.")
    ] = None,
    max_maneuver: MaxManeuverOpt = MAX_MANEUVER_S,
    bus: Annotated[
        str | None,
        typer.Option(
            help="Replay a session the bus holds instead of a file: nats://HOST:PORT (the "
            "user and password: OVERPLOT_BUS_USER, OVERPLOT_BUS_PASSWORD)."
        ),
    ] = None,
    stream: Annotated[str | None, typer.Option(help="The bus's stream (with --bus).")] = None,
    since: Annotated[
        str | None,
        typer.Option(help=f"From this time (with --bus; default: the oldest held): {WHEN}."),
    ] = None,
    until: Annotated[
        str | None,
        typer.Option(help=f"To this time (with --bus; default: the newest held): {WHEN}."),
    ] = None,
) -> None:
    """Run the comparison engine over a recorded flight, as it would have run live.

    The flight is a file, or, with --bus and --stream, the telemetry an 'overplot engine'
    published to the bus from --since to --until (the bus keeps the engine's --history-s)."""
    source: Path | BusSource
    if bus is not None:
        source = _bus_source(file, bus, stream, since, until, channel_map)
    elif file is None:
        fail("replay needs a FILE, or --bus URL --stream NAME")
    elif stream is not None or since is not None or until is not None:
        fail("--stream, --since and --until go with --bus")
    else:
        source = file
    run, printed = run_file(
        source,
        models=models,
        testpoint=testpoint,
        channel_map=channel_map,
        init_at_s=init_at,
        speed=speed,
        record=record,
        max_maneuver_s=max_maneuver,
        hard_copies=report is not None,
    )
    if metrics_json is not None:
        metrics_json.write_text(json.dumps(run, indent=1) + "\n", encoding="utf-8")
    if report is not None:
        _print(printed, report, "--report: no maneuver in the data to print")


def parse_when(text: str, *, now: datetime | None = None) -> datetime:
    """The time ``text`` names (``WHEN``: an offset-less ISO time is UTC, as the bus's
    timestamps and the recordings' names are), aware, in UTC.

    Raises
    ------
    ValueError
        For text of neither form, naming the forms.
    """
    relative = _RELATIVE.match(text.strip())
    if relative:
        back_s = float(relative[1]) * _UNIT_S[relative[2]]
        return (now or datetime.now(UTC)) - timedelta(seconds=back_s)
    try:
        when = datetime.fromisoformat(text.strip())
    except ValueError:
        raise ValueError(f"time {text!r}: expected {WHEN}") from None
    return when.replace(tzinfo=UTC) if when.tzinfo is None else when.astimezone(UTC)


def _bus_source(
    file: Path | None,
    bus: str,
    stream: str | None,
    since: str | None,
    until: str | None,
    channel_map: Path | None,
) -> BusSource:
    """The bus's session that ``replay --bus`` reads, its times parsed once, here."""
    from overplot.bus.replay import BusSource

    if file is not None:
        fail("replay reads a FILE or --bus, not both")
    if stream is None:
        fail("--bus needs --stream NAME (the engine's stream)")
    if channel_map is not None:
        fail("--map names a file's parameters; the bus carries the engine's channels")
    try:
        return BusSource(
            bus, stream, since=None if since is None else parse_when(since),
            until=None if until is None else parse_when(until),
        )  # fmt: skip
    except ValueError as exc:
        fail(str(exc))


def run_file(
    file: Path | BusSource,
    *,
    models: Path,
    testpoint: str,
    channel_map: Path | None,
    init_at_s: float | None = None,
    speed: float = 0.0,
    record: Path | None = None,
    max_maneuver_s: float = MAX_MANEUVER_S,
    hard_copies: bool = False,
) -> tuple[dict[str, Any], list[ManeuverRecord]]:
    """A flight file (``--map``: its parameters named), or a session the bus holds, through
    the engine, as ``replay`` runs it and ``report`` of a file does: the metrics (with the
    reader's ``input``), printed as the replay summary, and, with ``hard_copies``, every
    maneuver's hard-copy record; ``record``, the folder to record the session to (made once
    the file is found usable)."""
    from overplot.bank.bank import ModelBank
    from overplot.cli.tables import replay_summary
    from overplot.compare.file_run import run_frames
    from overplot.report import from_result
    from overplot.telemetry.channel_map import ChannelMap
    from overplot.telemetry.sources import FlightFrames, open_frames

    try:
        cards = ModelBank(models).cards(testpoint)
    except KeyError as exc:
        fail(str(exc.args[0]))
    frames: FlightFrames
    if isinstance(file, Path):
        frames = open_frames(file, ChannelMap.load(channel_map) if channel_map else None)
    else:
        from overplot.bus.replay import read_bus  # the bus's client only for the bus

        frames = read_bus(file)
    printed: list[ManeuverRecord] = []
    _, metrics = run_frames(
        frames,
        str(file),
        cards,
        init_at_s=init_at_s,
        speed=speed,
        record=record,
        max_maneuver_s=max_maneuver_s,
        on_maneuver=(lambda result: printed.append(from_result(result))) if hard_copies else None,
    )
    replay_summary(metrics)
    return metrics, printed


def _print(records: list[ManeuverRecord], out: Path, none: str) -> None:
    from overplot.report import write_hard_copies

    if not records:
        fail(none)
    typer.echo(f"hard copy of {len(records)} maneuvers -> {write_hard_copies(records, out)}")


# -- hard copies ---------------------------------------------------------------------------
@app.command("report")
def report_command(
    source: Annotated[
        Path,
        typer.Argument(
            help="A recording folder (replay --record, demo), or a flight file (.csv, "
            ".parquet/.pq, .mat, .ch10/.c10: run through the engine, with --models and "
            "--testpoint)."
        ),
    ],
    out: Annotated[Path, typer.Option("--out", help="The PDF to write.")],
    maneuver: Annotated[
        int | None, typer.Option(help="The maneuver to print (default: every one).")
    ] = None,
    models: Annotated[Path | None, typer.Option(help="A flight file's model bank folder.")] = None,
    testpoint: Annotated[
        str | None, typer.Option(help="A flight file's test point, whose models to run.")
    ] = None,
    channel_map: Annotated[
        Path | None,
        typer.Option("--map", help="A flight file's parameters -> channels, TOML."),
    ] = None,
    max_maneuver: MaxManeuverOpt = MAX_MANEUVER_S,
) -> None:
    """Print the hard copy of a recording's maneuvers, or of a flight file's, to a PDF."""
    if not source.is_dir():
        if models is None or testpoint is None:
            fail(f"{source}: a flight file needs --models DIR and --testpoint NAME (and --map)")
        _, printed = run_file(
            source,
            models=models,
            testpoint=testpoint,
            channel_map=channel_map,
            max_maneuver_s=max_maneuver,
            hard_copies=True,
        )
        if maneuver is not None:
            printed = [r for r in printed if r.number == maneuver]
        which = "" if maneuver is None else f" {maneuver}"
        _print(printed, out, f"{source}: no maneuver{which} in the data to print")
        return
    from overplot.record import read_recording
    from overplot.report import from_recording, write_hard_copies

    rec = read_recording(source)
    numbers = rec.maneuver_numbers if maneuver is None else [maneuver]
    if maneuver is None:  # every maneuver held whole; those a cut recording lost are named
        cut = {n: rec.cut_short(rec.maneuver(n)) for n in numbers}
        for missing in filter(None, cut.values()):
            typer.echo(f"overplot: left out: {missing}", err=True)
        numbers = [n for n in numbers if cut[n] is None]
    if not numbers:
        fail(f"{source}: the recording has no {'whole ' * bool(rec.maneuver_numbers)}maneuver")
    try:
        records = [from_recording(rec, n) for n in numbers]
    except KeyError as exc:
        fail(str(exc.args[0]))
    typer.echo(f"{len(records)} maneuvers -> {write_hard_copies(records, out)}")
