"""``overplot trim``, ``overplot linearize`` and ``overplot models build``: the nonlinear model
at a test point, and the model bank built from test-point cards."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from overplot.cli.app import AltOpt, JsonOpt, MachOpt, VtOpt, app, fail, finite

if TYPE_CHECKING:  # the commands import the models when they run, not when the CLI starts
    from overplot.aircraft.model import AircraftModel, TrimPoint

AircraftArg = Annotated[
    str, typer.Argument(help="f16 (Stevens & Lewis, built in), demo, x29like, or jsbsim:NAME.")
]
XcgOpt = Annotated[
    float | None,
    typer.Option(
        "--xcg", help="Centre of gravity, fraction of the mean aerodynamic chord.", callback=finite
    ),
]
WeightOpt = Annotated[float | None, typer.Option("--weight", help="Weight, lb.", callback=finite)]
TurnOpt = Annotated[
    float,
    typer.Option(
        "--turn-rate",
        help="Steady coordinated turn: heading rate, rad/s, positive right.",
        callback=finite,
    ),
]
PullUpOpt = Annotated[
    float,
    typer.Option(
        "--pull-up", help="Symmetric pull-up at gamma = 0: pitch rate, rad/s.", callback=finite
    ),
]


def _trimmed(
    aircraft_name: str,
    *,
    vt: float | None,
    mach: float | None,
    alt: float,
    xcg: float | None,
    weight: float | None,
    turn_rate: float,
    pull_up: float,
) -> tuple[AircraftModel, TrimPoint]:
    from overplot.aircraft.model import FlightCondition
    from overplot.aircraft.registry import make_aircraft, trim_aircraft

    if (vt is None) == (mach is None):
        fail("give exactly one of --vt FPS and --mach M")
    if turn_rate and pull_up:
        fail("give --turn-rate or --pull-up, not both")
    condition = FlightCondition(
        alt_ft=alt,
        vt_fps=vt,
        mach=mach,
        xcg=xcg,
        weight_lb=weight,
        turn_rate_radps=turn_rate,
        pull_up_radps=pull_up,
    )
    aircraft = make_aircraft(aircraft_name, xcg=xcg, weight_lb=weight)
    return aircraft, trim_aircraft(aircraft, condition)


def _trim_json(point: TrimPoint) -> dict[str, Any]:
    condition = {k: v for k, v in vars(point.condition).items() if v is not None}
    return {
        "aircraft": point.aircraft,
        "condition": condition,
        "state": point.state,
        "controls": point.controls,
        "outputs": point.outputs,
        "residual": point.residual,
    }


@app.command()
def trim(
    aircraft: AircraftArg,
    alt: AltOpt,
    vt: VtOpt = None,
    mach: MachOpt = None,
    xcg: XcgOpt = None,
    weight: WeightOpt = None,
    turn_rate: TurnOpt = 0.0,
    pull_up: PullUpOpt = 0.0,
    as_json: JsonOpt = False,
) -> None:
    """Trim the nonlinear model: level flight, a coordinated turn or a pull-up.

    Straight and level by default; --turn-rate for a steady coordinated turn, --pull-up for a
    symmetric pull-up. Fails, with the residual, where the condition cannot be trimmed."""
    _, point = _trimmed(
        aircraft,
        vt=vt,
        mach=mach,
        alt=alt,
        xcg=xcg,
        weight=weight,
        turn_rate=turn_rate,
        pull_up=pull_up,
    )
    if as_json:
        typer.echo(json.dumps(_trim_json(point), indent=1))
        return
    from overplot.cli.tables import trim_table

    trim_table(point)


def _names(option: str | None) -> list[str] | None:
    return None if option is None else [n.strip() for n in option.split(",") if n.strip()]


@app.command()
def linearize(
    aircraft: AircraftArg,
    alt: AltOpt,
    vt: VtOpt = None,
    mach: MachOpt = None,
    xcg: XcgOpt = None,
    weight: WeightOpt = None,
    turn_rate: TurnOpt = 0.0,
    pull_up: PullUpOpt = 0.0,
    states: Annotated[str | None, typer.Option(help="States to keep, comma-separated.")] = None,
    inputs: Annotated[str | None, typer.Option(help="Controls to keep, comma-separated.")] = None,
    outputs: Annotated[str | None, typer.Option(help="Channels to keep, comma-separated.")] = None,
    as_json: JsonOpt = False,
) -> None:
    """Trim, then linearize by central differences: the continuous A, B, C, D with names."""
    from overplot.aircraft.registry import linearize_aircraft

    model, point = _trimmed(
        aircraft,
        vt=vt,
        mach=mach,
        alt=alt,
        xcg=xcg,
        weight=weight,
        turn_rate=turn_rate,
        pull_up=pull_up,
    )
    linear = linearize_aircraft(
        model, point, states=_names(states), inputs=_names(inputs), outputs=_names(outputs)
    )
    if as_json:
        typer.echo(
            json.dumps(
                {
                    "states": list(linear.states),
                    "inputs": list(linear.inputs),
                    "outputs": list(linear.outputs),
                    "A": linear.A.tolist(),
                    "B": linear.B.tolist(),
                    "C": linear.C.tolist(),
                    "D": linear.D.tolist(),
                    "trim": _trim_json(point),
                },
                indent=1,
            )
        )
        return
    from overplot.cli.tables import linear_model_tables

    linear_model_tables(linear, point)


models = typer.Typer(help="Build and inspect the model bank.", no_args_is_help=True)
app.add_typer(models, name="models")


@models.command("build")
def models_build(
    cards: Annotated[Path, typer.Argument(help="Test-point cards, TOML.")],
    out: Annotated[Path, typer.Option("--out", help="Folder for the model cards and index.")],
    workers: Annotated[int, typer.Option(help="Test points built in parallel.")] = 2,
) -> None:
    """Trim, linearize and discretize every test point of CARDS.toml into model cards."""
    from rich.progress import Progress

    from overplot.bank.build import build_bank
    from overplot.bank.testpoints import load_cards

    points = load_cards(cards)
    with Progress(transient=False) as progress:
        task = progress.add_task("building test points", total=len(points))
        index = build_bank(
            points, out, workers=workers, on_done=lambda _name: progress.advance(task)
        )
    typer.echo(f"{len(points)} test points -> {index}")
