"""The ``overplot`` command (DESIGN.md, "The command line"): one module a command group, each
registering its commands on the one app of ``cli.app``.

Errors a user can cause (``OverplotError``: a bad card, an untrimmable condition; a missing
file) print one line on stderr and exit with status 1, a bad option value (a usage error) one
line and status 2; nothing else is caught, so a bug still shows its traceback.

The command runs BLAS on one thread unless the environment says otherwise (``cli.blas``): set
before numpy loads, so ``cli.blas`` is imported first.
"""

from __future__ import annotations

# First, before any module loads numpy: the BLAS threads are fixed when it loads.
from overplot.cli import blas  # noqa: F401

import sys

import typer

# Typer carries its own click; its usage errors are these (typer exports only their base).
from typer._click.exceptions import ClickException, NoArgsIsHelpError

# Imported for their commands, in the order ``overplot --help`` lists them.
from overplot.cli import live, engine, models, sim, replay, identify, inspect, campaign  # noqa: F401
from overplot.cli.app import app
from overplot.errors import OverplotError

__all__ = ["app", "main"]


def main() -> None:
    try:
        code = app(standalone_mode=False)
    except NoArgsIsHelpError as exc:  # ``overplot trim``: the help, as asked
        exc.show()
        sys.exit(exc.exit_code)
    except ClickException as exc:  # a bad option or argument: one line too
        ctx = getattr(exc, "ctx", None)  # a usage error knows its command
        where = f" (see '{ctx.command_path} --help')" if ctx is not None else ""
        typer.echo(f"overplot: {exc.format_message()}{where}", err=True)
        sys.exit(exc.exit_code)
    except typer.Abort:
        typer.echo("overplot: aborted", err=True)
        sys.exit(1)
    except (OverplotError, OSError) as exc:
        typer.echo(f"overplot: {exc}", err=True)
        sys.exit(1)
    sys.exit(code if isinstance(code, int) else 0)
