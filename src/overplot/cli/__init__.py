"""The ``overplot`` command (DESIGN.md, "The command line"): one module a command group, each
registering its commands on the one app of ``cli.app``.

Errors a user can cause (``OverplotError``: a bad card, an untrimmable condition; a missing
file) print one line on stderr and exit with status 1; nothing else is caught, so a bug still
shows its traceback.
"""

from __future__ import annotations

import sys

import typer

# Imported for their commands, in the order ``overplot --help`` lists them.
from overplot.cli import live, models, sim, replay, identify  # noqa: F401
from overplot.cli.app import app
from overplot.errors import OverplotError

__all__ = ["app", "main"]


def main() -> None:
    try:
        app()
    except (OverplotError, OSError) as exc:
        typer.echo(f"overplot: {exc}", err=True)
        sys.exit(1)
