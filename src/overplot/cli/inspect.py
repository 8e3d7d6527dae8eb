"""``overplot inspect``: what a flight file holds, before anything else is run on it."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from overplot.cli.app import JsonOpt, app, fail

if TYPE_CHECKING:
    from rich.console import Console

    from overplot.analysis.inspection import FileSummary


@app.command()
def inspect(
    file: Annotated[Path, typer.Argument(help="Flight data: .csv, .parquet, .mat or .ch10.")],
    channel_map: Annotated[
        Path | None, typer.Option("--map", help="Parameter -> channel map, TOML.")
    ] = None,
    models: Annotated[
        Path | None, typer.Option(help="A model bank, for the surfaces' sign and scale check.")
    ] = None,
    testpoint: Annotated[str | None, typer.Option(help="The test point of --models.")] = None,
    as_json: JsonOpt = False,
) -> None:
    """What a file holds: parameters, rate, span, gaps, jitter, channels, maneuvers.

    A Chapter 10 file's channels with their data types and whether overplot reads them; with
    --models and --testpoint, each surface's sign and scale checked against the card's
    control derivative, and the line of the map that fixes a disagreement."""
    from overplot.analysis.inspection import inspect_file
    from overplot.bank.bank import ModelBank
    from overplot.telemetry.channel_map import ChannelMap

    if (models is None) != (testpoint is None):
        fail("the sign check needs both --models DIR and --testpoint NAME")
    cmap = ChannelMap.load(channel_map) if channel_map is not None else None
    cards = None
    if models is not None and testpoint is not None:
        try:
            cards = ModelBank(models).cards(testpoint)
        except KeyError as exc:
            fail(str(exc.args[0]))
    if not file.is_file():
        fail(f"{file}: no such file")
    summary = inspect_file(file, cmap, cards)
    if as_json:
        typer.echo(json.dumps(summary.to_dict()))
        return
    from overplot.cli.tables import console

    render(summary, console)


def render(s: FileSummary, out: Console) -> None:
    """The summary as tables and lines, 80 columns."""
    from rich.table import Table

    out.print(f"[bold]{s.path.name}[/] ({s.kind})", highlight=False)
    if s.ch10 is not None:
        table = Table(title="Chapter 10 channels", title_justify="left")
        for name in ("id", "type", "name", "packets", "read"):
            table.add_column(
                name,
                no_wrap=name != "read",
                justify="right" if name in ("id", "packets") else "left",
            )
        for c in s.ch10.channels:
            table.add_row(str(c.channel_id), c.kind, c.name, str(c.packets),
                          ("yes: " if c.readable else "no: ") + c.why)  # fmt: skip
        out.print(table)
        for note in s.ch10.notes:
            out.print(f"note: {note}", highlight=False, soft_wrap=True)
    table = Table(title=f"parameters ({len(s.parameters)})", title_justify="left")
    table.add_column("parameter", no_wrap=True)
    table.add_column("is", no_wrap=True)
    for p in s.parameters:
        what = {"time": "the time", "mapped": f"-> {p.channel}", "channel": "a channel"}
        table.add_row(p.name, what.get(p.role, "not mapped"))
    out.print(table)
    if s.problem is not None:
        out.print(s.problem, highlight=False, soft_wrap=True)
        return
    out.print(
        f"{s.samples} samples at {s.rate_hz:.4g} Hz (period {s.period_s * 1e3:.4g} ms), "
        f"{s.span_s[0]:.6g} to {s.span_s[1]:.6g} s; {s.input.describe()}",
        highlight=False,
        soft_wrap=True,
    )
    gaps = "; ".join(f"{a:.6g} to {b:.6g} s ({b - a:.3g} s)" for a, b in s.gaps)
    out.print(
        f"gaps: {len(s.gaps)}" + (f": {gaps}" if gaps else ""), highlight=False, soft_wrap=True
    )
    if s.jitter_at_s is None or s.jitter_pct < 0.005:  # below the table's 0.01 % digit
        out.print("clock jitter: none", highlight=False)
    else:
        at = f" (the step ending at {s.jitter_at_s:.6g} s)"
        out.print(f"clock jitter: {s.jitter_pct:.2f} % of the period{at}", highlight=False)
    table = Table(title="channels", title_justify="left")
    for name in ("channel", "min", "max", "unit"):
        table.add_column(name, no_wrap=True, justify="left" if name == "channel" else "right")
    for name, (lo, hi, unit) in s.ranges.items():
        table.add_row(name, f"{lo:.5g}", f"{hi:.5g}", unit)
    out.print(table)
    table = Table(title=f"maneuvers ({len(s.maneuvers)})", title_justify="left")
    for name in ("#", "start s", "end s", "moved (largest departure from trim)"):
        table.add_column(
            name, justify="right" if name != "moved (largest departure from trim)" else "left"
        )
    for m in s.maneuvers:
        moved = "\n".join(f"{c} {v:.3g}" for c, v in m.moved.items())  # a name never wraps
        table.add_row(str(m.number), f"{m.start_s:.6g}", f"{m.end_s:.6g}", moved)
    out.print(table)
    if s.checks:
        out.print("[bold]sign and scale of the surfaces[/] (against the card):")
    for check in s.checks:
        out.print(check.line, highlight=False, soft_wrap=True)
        if (fix := s.fixes.get(check.surface)) is not None:
            out.print(f"  fix: {fix}", highlight=False, soft_wrap=True)
