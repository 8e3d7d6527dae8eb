"""``overplot identify``: which derivatives explain a mismatch between flight and model."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from overplot.cli.app import JsonOpt, app, fail


@app.command()
def identify(
    recording: Annotated[
        Path,
        typer.Argument(help="A recording folder, or flight data (.csv, .parquet, .mat, .ch10)."),
    ],
    maneuver: Annotated[int, typer.Option(help="The maneuver to identify from (1, 2, ...).")] = 1,
    params: Annotated[
        str | None,
        typer.Option(
            help="Derivatives to estimate, comma-separated (L_beta,N_r,...); "
            "default: the axis's identifiable set."
        ),
    ] = None,
    out: Annotated[Path | None, typer.Option(help="Write the updated model card, JSON.")] = None,
    as_json: JsonOpt = False,
    models: Annotated[Path | None, typer.Option(help="Flight data: the model bank.")] = None,
    testpoint: Annotated[str | None, typer.Option(help="Flight data: the test point.")] = None,
    axis: Annotated[
        str | None, typer.Option(help="longitudinal or lateral (default: what the maneuver moved).")
    ] = None,
    channel_map: Annotated[
        Path | None, typer.Option("--map", help="Flight data: parameter -> channel map, TOML.")
    ] = None,
) -> None:
    """Which derivatives explain a mismatch: estimates, uncertainty, the updated card.

    The Klein & Morelli method (Gauss-Newton output error, Cramer-Rao bounds) on one maneuver
    of a recording, or of flight data (CSV, Parquet, MATLAB, Chapter 10; --map names its
    parameters' channels)."""
    from overplot.analysis.from_recording import (
        maneuver_axis,
        maneuver_record,
        recording_cards,
    )
    from overplot.analysis.identify import identify_card
    from overplot.record import read_recording

    if recording.is_dir():
        rec = read_recording(recording)
        cards = recording_cards(rec)
        try:
            chosen = axis or maneuver_axis(rec, maneuver)
            card = cards[chosen]
            records = [maneuver_record(rec, maneuver, card)]
        except KeyError as exc:
            fail(str(exc.args[0]))
    else:
        if models is None or testpoint is None:
            fail("flight data needs --models DIR and --testpoint NAME (and --map MAP.toml)")
        from overplot.analysis.airframe import AXES
        from overplot.analysis.identify import CARD_AXES
        from overplot.analysis.records import record_from_table
        from overplot.analysis.windows import GAP_PERIODS, maneuver_windows, time_gaps
        from overplot.bank.bank import ModelBank
        from overplot.telemetry.channel_map import ChannelMap
        from overplot.telemetry.sources import read_table

        data = read_table(recording, ChannelMap.load(channel_map) if channel_map else None)
        chosen = axis or "lateral"
        try:
            card = ModelBank(models).cards(testpoint)[chosen]
        except KeyError as exc:
            fail(str(exc.args[0]))
        form = AXES[CARD_AXES[chosen]]
        movers = {c: data.channel(c) for c in form.inputs if c in data.schema}
        windows = maneuver_windows(data.t_s, movers) if movers else []
        gaps = time_gaps(data.t_s)  # gaps are data: no window spans one; the user is told
        if gaps:
            spans = ", ".join(f"{a:g}-{b:g} s" for a, b in gaps)
            typer.echo(
                f"{recording}: {len(gaps)} time gap(s) (steps over {GAP_PERIODS:g} sample "
                f"periods), no maneuver spans one: {spans}",
                err=as_json,  # stdout stays one JSON object
            )
        if not 1 <= maneuver <= len(windows):
            fail(f"{recording}: no maneuver {maneuver}; found {len(windows)} in the inputs")
        start, end = windows[maneuver - 1]
        records = [
            record_from_table(
                data,
                inputs=form.inputs,
                outputs=form.outputs,
                start_s=start,
                end_s=end,
                name=recording.name,
            )
        ]
    names = None if params is None else [p.strip() for p in params.split(",") if p.strip()]
    result = identify_card(card, records, params=names)
    if out is not None and result.card is not None:
        result.card.save(out)
    if as_json:
        typer.echo(result.estimate.to_json())
        return
    typer.echo(f"{card.testpoint}, {chosen} axis, maneuver {maneuver}:")
    typer.echo(result.estimate.render())
    typer.echo(result.estimate.verdict())
    if out is not None:
        typer.echo(
            f"updated card -> {out}"
            if result.card is not None
            else "no card written: a stick-driven card is updated by rebuilding the bank"
        )
