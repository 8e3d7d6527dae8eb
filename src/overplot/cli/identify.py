"""``overplot identify``: which derivatives explain a mismatch between flight and model."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Annotated

import typer

from overplot.cli.app import JsonOpt, app, fail


def _numbers(spec: str, available: Sequence[int], where: str, found: str = "") -> list[int]:
    """The maneuvers ``--maneuver`` names (``N``, ``N,M,...`` or ``all``) among ``available``,
    or one line saying how many there are."""
    if not available:
        fail(f"{where}: no maneuver; it has none{found}")
    if spec.strip() == "all":
        return list(available)
    try:
        numbers = [int(part) for part in spec.split(",") if part.strip()]
    except ValueError:
        fail(f"--maneuver takes N, N,M,... or all; got {spec!r}")
    if not numbers:
        fail(f"--maneuver takes N, N,M,... or all; got {spec!r}")
    for number in numbers:
        if number not in available:
            fail(f"{where}: no maneuver {number}; it has {len(available)}{found}")
    return numbers


@app.command()
def identify(
    recordings: Annotated[
        list[Path],
        typer.Argument(
            help="Recording folders, or flight data (.csv, .parquet, .mat, .ch10), one or more."
        ),
    ],
    maneuver: Annotated[
        str,
        typer.Option(
            help="The maneuvers to identify from, jointly: N, N,M,... or all (of the axis)."
        ),
    ] = "1",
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
    from overplot.analysis.records import Record
    from overplot.lti.card import ModelCard
    from overplot.record import read_recording

    chosen = axis
    card: ModelCard | None = None
    records: list[Record] = []
    labels: list[tuple[Path, list[int]]] = []
    for recording in recordings:
        if recording.is_dir():
            rec = read_recording(recording)
            cards = recording_cards(rec)
            try:
                numbers = _numbers(maneuver, rec.maneuver_numbers, str(recording))
                axes = {n: maneuver_axis(rec, n) for n in numbers}
                if maneuver.strip() == "all":
                    # every maneuver of the axis asked for, or of the first maneuver's
                    chosen = chosen or (axes[numbers[0]] if numbers else None)
                    numbers = [n for n in numbers if axes[n] == chosen]
                    if not numbers:
                        fail(f"{recording}: no {chosen} maneuver among its {len(axes)}")
                elif chosen is None and len(set(axes.values())) > 1:
                    fail(f"{recording}: maneuvers {numbers} exercise different axes: "
                         "identify one axis at a time (--axis)")  # fmt: skip
                chosen = chosen or axes[numbers[0]]
                found = cards[chosen]
                maneuvers = [maneuver_record(rec, n, found) for n in numbers]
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
            chosen = chosen or "lateral"
            try:
                found = ModelBank(models).cards(testpoint)[chosen]
            except KeyError as exc:
                fail(str(exc.args[0]))
            form = AXES[CARD_AXES[chosen]]
            movers = {c: data.channel(c) for c in form.inputs if c in data.schema}
            windows = maneuver_windows(data.t_s, movers) if movers else []
            gaps = time_gaps(data.t_s)  # gaps are data: no window spans one; the user is told
            if gaps:
                spans = ", ".join(f"{t0:g}-{t1:g} s" for t0, t1 in gaps)
                typer.echo(
                    f"{recording}: {len(gaps)} time gap(s) (steps over {GAP_PERIODS:g} sample "
                    f"periods), no maneuver spans one: {spans}",
                    err=as_json,  # stdout stays one JSON object
                )
            numbers = _numbers(
                maneuver, range(1, len(windows) + 1), str(recording), " in its inputs"
            )
            maneuvers = [
                record_from_table(
                    data,
                    inputs=form.inputs,
                    outputs=form.outputs,
                    start_s=windows[n - 1][0],
                    end_s=windows[n - 1][1],
                    name=recording.name,
                )
                for n in numbers
            ]
        if card is not None and found.testpoint != card.testpoint:
            fail(f"{recording}: test point {found.testpoint}, not {card.testpoint}: "
                 "identify one test point at a time")  # fmt: skip
        card = found
        if len(recordings) > 1:  # the records' names say which file each came from
            maneuvers = [
                r
                if r.name.startswith(recording.name)
                else replace(r, name=f"{recording.name} {r.name}")
                for r in maneuvers
            ]
        records += maneuvers
        labels.append((recording, numbers))
    assert card is not None and chosen is not None  # typer requires one recording at least
    names = None if params is None else [p.strip() for p in params.split(",") if p.strip()]
    result = identify_card(card, records, params=names)
    if out is not None and result.card is not None:
        result.card.save(out)
    if as_json:
        typer.echo(result.estimate.to_json())
        return
    typer.echo(f"{card.testpoint}, {chosen} axis, {_maneuvers(labels)}:")
    typer.echo(result.estimate.render())
    typer.echo(result.estimate.verdict())
    if (correlated := result.estimate.correlated_line()) is not None:
        typer.echo(correlated)
    if out is not None:
        typer.echo(
            f"updated card -> {out}"
            if result.card is not None
            else "no card written: a stick-driven card is updated by rebuilding the bank"
        )


def _maneuvers(labels: list[tuple[Path, list[int]]]) -> str:
    """The header's maneuvers: ``maneuver 3`` for one, ``maneuvers 1, 2`` for several of one
    file, ``maneuvers 1, 2 of A; 3 of B`` for several files."""
    if len(labels) == 1:
        numbers = labels[0][1]
        if len(numbers) == 1:
            return f"maneuver {numbers[0]}"
        return "maneuvers " + ", ".join(map(str, numbers))
    return "maneuvers " + "; ".join(
        f"{', '.join(map(str, numbers))} of {path.name}" for path, numbers in labels
    )
