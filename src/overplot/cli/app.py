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


# -- the checks of option values every command shares -------------------------------------
# Typer's own ``min``/``max`` let NaN through (every comparison with it is false), so numbers
# are checked here; a failed check is a usage error, which ``cli.main`` prints as one line.
PORTS = (0, 65535)
"""The ports a server may listen on (0: any free one)."""


def finite(value: float | None) -> float | None:
    """An option's callback: a number, not NaN nor infinite."""
    if value is not None and not math.isfinite(value):
        raise typer.BadParameter(f"{value!r} is not a finite number")
    return value


def non_negative(value: float | None) -> float | None:
    """An option's callback: a finite number, 0 or more."""
    if finite(value) is not None and value is not None and value < 0:
        raise typer.BadParameter(f"{value!r} is below 0")
    return value


def valid_port(value: int | None) -> int | None:
    """An option's callback: a port to listen on (``PORTS``)."""
    if value is not None and not PORTS[0] <= value <= PORTS[1]:
        raise typer.BadParameter(f"{value} is not a port ({PORTS[0]} to {PORTS[1]})")
    return value


def positive(value: float | None) -> float | None:
    """An option's callback: a finite number above 0."""
    if finite(value) is not None and value is not None and value <= 0:
        raise typer.BadParameter(f"{value!r} is not above 0")
    return value


MaxManeuverOpt = Annotated[
    float,
    typer.Option(
        "--max-maneuver-s",
        callback=positive,
        help="A maneuver still open after this many seconds (a held input) is closed as "
        "'too long', scored and printed.",
    ),
]


# -- the flight condition, as trim, linearize and sim take it ------------------------------
VtOpt = Annotated[float | None, typer.Option("--vt", help="True airspeed, ft/s.", callback=finite)]
MachOpt = Annotated[
    float | None, typer.Option("--mach", help="Mach number (instead of --vt).", callback=finite)
]
_ALT_OPTION = typer.Option("--alt", help="Altitude, ft.", callback=finite)
AltOpt = Annotated[float, _ALT_OPTION]
OptionalAltOpt = Annotated[float | None, _ALT_OPTION]
"""``--alt`` where a default condition applies without it (``sim``: the script's)."""
