"""The ``overplot`` command's root: the Typer app every command group registers on, and the
one way a command fails (DESIGN.md, "The command line").
"""

from __future__ import annotations

import math
from typing import Annotated, NoReturn

import typer

from overplot import __version__

app = typer.Typer(
    name="overplot",
    help="Predict the aircraft's response to the pilot's own inputs and overplot it live "
    "against the flight data (the X-29A real-time comparison method).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def fail(message: str) -> NoReturn:
    """One clear line on stderr, then a non-zero exit."""
    typer.echo(f"overplot: {message}", err=True)
    raise typer.Exit(code=1)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"overplot {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
) -> None:
    """overplot: real-time overplots of flight data against model predictions."""


JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON object, for scripts.")]
MaxManeuverOpt = Annotated[
    float,
    typer.Option(
        "--max-maneuver-s",
        help="A maneuver still open after this many seconds (a held input) is closed as "
        "'too long', scored and printed.",
    ),
]


def max_maneuver_s(value: float) -> float:
    """``--max-maneuver-s`` checked: a positive number of seconds, else one line and exit 1."""
    if not (math.isfinite(value) and value > 0):
        fail(f"--max-maneuver-s must be a positive number of seconds, got {value}")
    return value
