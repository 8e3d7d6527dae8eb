"""``overplot identify``: which derivatives explain a mismatch between flight and model."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from overplot.cli.app import JsonOpt, app, fail

if TYPE_CHECKING:
    import numpy as np

    from overplot.analysis.records import Record
    from overplot.lti.card import ModelCard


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
    check: Annotated[
        list[Path] | None,
        typer.Option(
            help="Recordings or flight data the updated model predicts (every maneuver of the "
            "axis): Theil's U and rms per output. Repeat for several."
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

    The Klein & Morelli method (Gauss-Newton output error, Cramer-Rao bounds) on maneuvers
    of recordings, or of flight data (CSV, Parquet, MATLAB, Chapter 10; --map names its
    parameters' channels), estimated jointly; --check predicts other files with the result."""
    import numpy as np

    from overplot.analysis.airframe import flown_condition
    from overplot.analysis.identify import CARD_AXES, identify_card

    source = _Source(models, testpoint, channel_map, as_json)
    chosen = axis
    card: ModelCard | None = None
    records: list[Record] = []
    labels: list[tuple[Path, list[int]]] = []
    # Where the maneuvers were flown: the card's model is rebuilt there (airframe).
    flown: dict[str, list[np.ndarray]] = {}
    markers: list[dict[str, Any]] = []  # the engineers', in the maneuvers identified
    for recording in recordings:
        found, chosen, maneuvers, numbers = source.maneuvers(recording, maneuver, chosen)
        markers += source.markers
        for c, values in source.flown.items():
            flown.setdefault(c, []).append(values)
        if card is not None and found.testpoint != card.testpoint:
            fail(f"{recording}: test point {found.testpoint}, not {card.testpoint}: "
                 "identify one test point at a time")  # fmt: skip
        card = found
        records += _named(maneuvers, recording, len(recordings) > 1)
        labels.append((recording, numbers))
    assert card is not None and chosen is not None  # typer requires one recording at least
    names = None if params is None else [p.strip() for p in params.split(",") if p.strip()]
    samples = {c: np.concatenate(v) for c, v in flown.items()}
    condition = flown_condition(card, samples)
    result = identify_card(card, records, params=names, condition=condition)
    validation = None
    if check:
        from overplot.analysis.airframe import AXES
        from overplot.analysis.outliers import despike
        from overplot.analysis.validation import check_model

        checked: list[Record] = []
        for other in check:
            found, _, maneuvers, _ = source.maneuvers(other, "all", chosen)
            if found.testpoint != card.testpoint:
                fail(f"--check {other}: test point {found.testpoint}, not {card.testpoint}")
            checked += [despike(r).record for r in _named(maneuvers, other, True)]
        validation = check_model(result.model, checked, outputs=AXES[CARD_AXES[chosen]].outputs)
    if out is not None and result.card is not None:
        result.card.save(out)
    if as_json:
        typer.echo(
            result.estimate.to_json(
                check=None if validation is None else validation.to_dict(), markers=markers
            )
        )
        return
    typer.echo(f"{card.testpoint}, {chosen} axis, {_maneuvers(labels)}:")
    typer.echo(result.estimate.render())
    typer.echo(result.estimate.verdict())
    if (correlated := result.estimate.correlated_line()) is not None:
        typer.echo(correlated)
    if validation is not None:
        typer.echo(validation.render())
    if out is not None:
        typer.echo(
            f"updated card -> {out}"
            if result.card is not None
            else "no card written: a stick-driven card is updated by rebuilding the bank"
        )


class _Source:
    """Reads the maneuvers of a recording folder or a flight data file, the same way for the
    files identified and the files checked."""

    def __init__(
        self, models: Path | None, testpoint: str | None, channel_map: Path | None, quiet: bool
    ) -> None:
        self.models, self.testpoint, self.channel_map, self.quiet = (
            models, testpoint, channel_map, quiet
        )  # fmt: skip
        # The last maneuvers' measured speed and altitude (airframe.FLOWN_CHANNELS).
        self.flown: dict[str, np.ndarray] = {}
        # The last recording's markers in its maneuvers (a flight file has none).
        self.markers: list[dict[str, Any]] = []

    def maneuvers(
        self, path: Path, spec: str, chosen: str | None
    ) -> tuple[ModelCard, str, list[Record], list[int]]:
        """The card, the axis, the maneuvers' records and their numbers."""
        self.markers = []
        if path.is_dir():
            return self._recording(path, spec, chosen)
        return self._flight_data(path, spec, chosen)

    def _recording(
        self, path: Path, spec: str, chosen: str | None
    ) -> tuple[ModelCard, str, list[Record], list[int]]:
        from overplot.analysis.from_recording import (
            flown_samples,
            maneuver_axis,
            maneuver_record,
            recording_cards,
        )
        from overplot.record import read_recording

        rec = read_recording(path)
        cards = recording_cards(rec)
        try:
            numbers = _numbers(spec, rec.maneuver_numbers, str(path))
            axes = {n: maneuver_axis(rec, n) for n in numbers}
            if spec.strip() == "all":
                # every maneuver of the axis asked for, or of the first maneuver's
                chosen = chosen or (axes[numbers[0]] if numbers else None)
                numbers = [n for n in numbers if axes[n] == chosen]
                if not numbers:
                    fail(f"{path}: no {chosen} maneuver among its {len(axes)}")
            elif chosen is None and len(set(axes.values())) > 1:
                fail(f"{path}: maneuvers {numbers} exercise different axes: "
                     "identify one axis at a time (--axis)")  # fmt: skip
            chosen = chosen or axes[numbers[0]]
            found = cards[chosen]
            self.flown = flown_samples(rec, numbers)
            self.markers = [
                {"recording": str(path), "maneuver": n, **m.to_dict()}
                for n in numbers
                for m in rec.markers_in(rec.maneuver(n))
            ]
            return found, chosen, [maneuver_record(rec, n, found) for n in numbers], numbers
        except KeyError as exc:
            fail(str(exc.args[0]))

    def _flight_data(
        self, path: Path, spec: str, chosen: str | None
    ) -> tuple[ModelCard, str, list[Record], list[int]]:
        if self.models is None or self.testpoint is None:
            fail("flight data needs --models DIR and --testpoint NAME (and --map MAP.toml)")
        from overplot.analysis.airframe import AXES
        from overplot.analysis.from_file import file_maneuvers
        from overplot.analysis.identify import CARD_AXES
        from overplot.analysis.windows import GAP_PERIODS
        from overplot.bank.bank import ModelBank
        from overplot.telemetry.channel_map import ChannelMap
        from overplot.telemetry.sources import read_table

        data = read_table(path, ChannelMap.load(self.channel_map) if self.channel_map else None)
        chosen = chosen or "lateral"
        try:
            found = ModelBank(self.models).cards(self.testpoint)[chosen]
        except KeyError as exc:
            fail(str(exc.args[0]))
        file = file_maneuvers(data, AXES[CARD_AXES[chosen]])
        if file.gaps:  # gaps are data: no maneuver spans one; the user is told
            spans = ", ".join(f"{t0:g}-{t1:g} s" for t0, t1 in file.gaps)
            typer.echo(
                f"{path}: {len(file.gaps)} time gap(s) (steps over {GAP_PERIODS:g} sample "
                f"periods), no maneuver spans one: {spans}",
                err=self.quiet,  # stdout stays one JSON object
            )
        numbers = _numbers(spec, range(1, len(file.windows) + 1), str(path), " in its inputs")
        self.flown = file.flown_samples(numbers)
        maneuvers = file.records(numbers, name=path.name)
        # A resampled clock, skipped channels: the user is told, once the file is usable (a
        # file refused says why in its one line).
        for note in data.input.notes:
            typer.echo(f"{path}: {note}", err=self.quiet)
        return found, chosen, maneuvers, numbers


def _named(maneuvers: list[Record], path: Path, several: bool) -> list[Record]:
    """The records, named after their file when several files are read (so that each says
    which file it came from)."""
    if not several:
        return maneuvers
    return [
        r if r.name.startswith(path.name) else replace(r, name=f"{path.name} {r.name}")
        for r in maneuvers
    ]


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
