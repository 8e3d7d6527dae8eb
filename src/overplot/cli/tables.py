"""Readable terminal tables for the command line (``--json`` is the form for scripts).

Every table fits the terminal's width (80 columns and up) without cutting a name or a
number: names and numbers never wrap, tables that do not fit side by side are stacked, and a
matrix wider than the terminal is printed in blocks of whole columns. Numbers have a fixed
number of significant digits; an entry below ``ROUNDOFF`` of its row's scale (the largest
magnitude in that matrix row, or in that list of values) is round-off and prints as 0.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray
from rich import box
from rich.console import Console, Group, RenderableType
from rich.measure import Measurement
from rich.table import Table

from overplot.aircraft.model import TrimPoint
from overplot.compare.maneuver import CUT_SHORT, describe_ending
from overplot.compare.metrics import AGREES, DISAGREES, NOT_EXCITED
from overplot.lti.statespace import StateSpace

console = Console()

ROUNDOFF = 1e-12
"""An entry smaller than this fraction of its row's scale prints as 0."""
VALUE_DIGITS = 6
"""Significant digits of a trim's values."""
MATRIX_DIGITS = 5
"""Significant digits of a matrix entry."""
MODE_DIGITS = 4
"""Significant digits of an eigenvalue and its frequency, damping and times."""
MAX_INITIALIZATIONS_LISTED = 8
"""More initializes than this: the summary gives the first and the last."""
_UNBOUNDED = 10_000  # characters: wider than any table here


def number(value: float, *, scale: float, digits: int) -> str:
    """``value`` to ``digits`` significant digits, or "0" if it is below ``ROUNDOFF`` of
    ``scale`` (the largest magnitude among the values it is shown with)."""
    if abs(value) < ROUNDOFF * scale:
        return "0"
    return f"{value:.{digits}g}"


def _row_scale(values: Sequence[float] | NDArray[np.float64]) -> float:
    finite = [abs(float(v)) for v in values if math.isfinite(v)]
    return max(finite, default=0.0)


def _width(table: Table, out: Console) -> int:
    """The width ``table`` takes without wrapping or cutting anything (measured as if the
    console were unbounded: a measurement is clamped to the width it is given)."""
    return Measurement.get(out, out.options.update_width(_UNBOUNDED), table).maximum


def _side_by_side(tables: Sequence[Table], out: Console, *, gap: int = 4) -> RenderableType:
    """The tables in rows of as many as fit the console's width, left to right."""
    rows: list[list[Table]] = []
    used = 0
    for table in tables:
        width = _width(table, out)
        if rows and used + gap + width <= out.width:
            rows[-1].append(table)
            used += gap + width
        else:
            rows.append([table])
            used = width
    grids = []
    for row in rows:
        grid = Table.grid(padding=(0, gap))
        grid.add_row(*row)
        grids.append(grid)
    return Group(*grids)


def _values_table(title: str, values: Mapping[str, float]) -> Table:
    table = Table(title=title, title_justify="left", show_header=False, box=None, pad_edge=False)
    table.add_column("name", style="bold", no_wrap=True)
    table.add_column("value", justify="right", no_wrap=True)
    scale = _row_scale(list(values.values()))
    for name, value in values.items():
        table.add_row(name, number(value, scale=scale, digits=VALUE_DIGITS))
    return table


def _condition_text(point: TrimPoint) -> str:
    return ", ".join(f"{k} {v:g}" for k, v in vars(point.condition).items() if v)


def trim_table(point: TrimPoint, *, out: Console = console) -> None:
    """The trimmed state, controls and outputs, and the residual."""
    out.print(
        f"[bold]{point.aircraft}[/] trimmed ({point.condition.kind}): {_condition_text(point)}"
    )
    groups = (("state", point.state), ("controls", point.controls), ("outputs", point.outputs))
    out.print(_side_by_side([_values_table(title, values) for title, values in groups], out))
    out.print(f"residual |xdot| = {point.residual:.3e}")


def _matrix_block(
    title: str, cells: list[list[str]], rows: Sequence[str], cols: Sequence[str]
) -> Table:
    table = Table(title=title, title_justify="left")
    table.add_column("", no_wrap=True)
    for col in cols:
        table.add_column(col, justify="right", no_wrap=True)
    for name, row in zip(rows, cells, strict=True):
        table.add_row(name, *row)
    return table


def matrix_tables(
    title: str,
    matrix: NDArray[np.float64],
    rows: Sequence[str],
    cols: Sequence[str],
    *,
    out: Console = console,
) -> list[Table]:
    """A named matrix as tables of whole columns, as many columns to a table as fit."""
    cells = [
        [number(float(v), scale=_row_scale(row), digits=MATRIX_DIGITS) for v in row]
        for row in np.asarray(matrix, dtype=np.float64)
    ]
    blocks: list[tuple[int, int]] = []
    start = 0
    while start < len(cols) or not blocks:
        end = start + 1
        while end < len(cols):
            trial = _matrix_block(
                title, [r[start : end + 1] for r in cells], rows, cols[start : end + 1]
            )
            if _width(trial, out) > out.width:
                break
            end += 1
        blocks.append((start, min(end, len(cols))))
        start = end
    if len(blocks) == 1:
        return [_matrix_block(title, cells, rows, cols)]
    return [
        _matrix_block(
            f"{title}, columns {a + 1}-{b} of {len(cols)}",
            [r[a:b] for r in cells],
            rows,
            cols[a:b],
        )
        for a, b in blocks
    ]


def modes_table(model: StateSpace) -> Table:
    """Eigenvalues with natural frequency and damping ratio, one row per mode."""
    table = Table(title="modes", title_justify="left")
    headers = ("eigenvalue", "wn (rad/s)", "zeta", "period (s)", "time to half/\ndouble (s)")
    for col in headers:
        table.add_column(col, justify="right", no_wrap=True)
    poles = sorted(model.poles(), key=lambda s: (abs(s), s.imag))
    d = MODE_DIGITS
    for s in poles:
        if s.imag < -1e-12:
            continue  # one row for a complex pair
        wn = abs(s)
        zeta = -s.real / wn if wn > 0 else float("nan")
        period = 2 * math.pi / s.imag if s.imag > 1e-12 else float("nan")
        half = math.log(2) / abs(s.real) if abs(s.real) > 1e-12 else float("inf")
        label = f"{s.real:.{d}g} ± {s.imag:.{d}g}j" if s.imag > 1e-12 else f"{s.real:.{d}g}"
        table.add_row(
            label,
            f"{wn:.{d}g}",
            f"{zeta:.{d}g}",
            f"{period:.{d}g}",
            f"{'double ' if s.real > 0 else ''}{half:.{d}g}",
        )
    return table


def linear_model_tables(model: StateSpace, point: TrimPoint, *, out: Console = console) -> None:
    """A, B, C and D with their names, then the modes."""
    out.print(
        f"[bold]{point.aircraft}[/] linearized about {_condition_text(point)} (continuous time)"
    )
    for title, matrix, rows, cols in (
        ("A", model.A, model.states, model.states),
        ("B", model.B, model.states, model.inputs),
        ("C", model.C, model.outputs, model.states),
        ("D", model.D, model.outputs, model.inputs),
    ):
        for table in matrix_tables(title, matrix, rows, cols, out=out):
            out.print(table)
    out.print(modes_table(model))


def _initialized(times: Sequence[float]) -> str:
    """When the run was initialized: every time, or the first and last of many (the metrics
    JSON's ``initializations`` has them all)."""
    if not times:
        return "never (no trimmed stretch found)"
    if len(times) == 1:
        return f"at {times[0]:.3f} s"
    if len(times) <= MAX_INITIALIZATIONS_LISTED:
        return f"{len(times)} times, at " + ", ".join(f"{t:.3f}" for t in times) + " s"
    return (
        f"{len(times)} times, first at {times[0]:.3f} s, last at {times[-1]:.3f} s "
        "(all of them: the metrics JSON's initializations)"
    )


def _verdict(maneuver: Mapping[str, Any]) -> str:
    """A maneuver's verdict on its linear prediction (the channels that disagree, and those
    not excited), and what ended it when that cut it short (its scores then cover only what
    was flown before)."""
    linear = maneuver["sources"].get("linear", {})
    failing = [c for c, v in linear.items() if v.get("verdict") == DISAGREES]
    quiet = [c for c, v in linear.items() if v.get("verdict") == NOT_EXCITED]
    verdict = f"[red]disagrees: {', '.join(failing)}[/]" if failing else "[green]agrees[/]"
    if quiet:
        verdict += f"; not excited: {', '.join(quiet)}"
    halted_by = maneuver.get("halted_by", "")
    if halted_by not in CUT_SHORT:
        return verdict
    return f"[yellow]{describe_ending(halted_by)}[/]; up to then {verdict}"


def _figure(value: float | None, spec: str) -> str:
    """A metric as the table prints it: blank where it is null (not excited, undefined)."""
    return "" if value is None else format(value, spec)


VERDICT_STYLE = {AGREES: "green", DISAGREES: "red", NOT_EXCITED: "dim"}


def replay_summary(metrics: dict[str, Any], *, out: Console = console) -> None:
    """The agreement of each channel over the run, the events, and each maneuver's verdict."""
    init = metrics["init_t"]
    times = metrics.get("initializations") or ([] if init is None else [init])
    out.print(
        f"[bold]{metrics['testpoint']}[/]: {metrics['frames']} paired frames, initialized "
        + _initialized(times)
    )
    if "input" in metrics:  # what the file's reader rejected (telemetry.intake)
        read, rejected = metrics["input"]["frames_read"], metrics["input"]["rejected"]
        out.print(
            f"input: {read} frames read, rejected: "
            + (", ".join(f"{k} {v}" for k, v in rejected.items()) or "none")
        )
        for note in metrics["input"].get("notes", []):
            out.print(f"input note: {note}", markup=False)
    for source, channels in metrics["sources"].items():
        # Seven columns in 80: a rule under the head, the columns two spaces apart.
        table = Table(
            title=f"agreement, {source} prediction, whole run",
            title_justify="left",
            box=box.SIMPLE_HEAD,
            show_edge=False,
            padding=(0, 0, 0, 1),
        )
        columns = ("channel", "verdict", "U", "rms", "noise", "max |err|", "band")
        for col in columns:
            table.add_column(col, justify="left" if col in columns[:2] else "right", no_wrap=True)
        for channel, m in channels.items():
            band = f"{m['tolerance']:.3g}" if m["tolerance"] is not None else "none"
            verdict = m["verdict"]
            table.add_row(
                channel,
                f"[{VERDICT_STYLE.get(verdict, 'default')}]{verdict}[/]",
                _figure(m["tic"], ".3f"),
                _figure(m["rms"], ".3g"),
                _figure(m["noise_rms"], ".2g"),
                _figure(m["max_abs"], ".3g"),
                band,
            )
        out.print(table)
    events = Table(title="events", title_justify="left")
    for col in ("kind", "channel", "start (s)", "end (s)"):
        events.add_column(col, no_wrap=True)
    events.add_column("detail", overflow="fold")  # free text: wraps, and folds a long word
    for e in metrics["events"]:
        end = "" if e["t_end"] is None else f"{e['t_end']:.3f}"
        events.add_row(e["kind"], e["channel"], f"{e['t_start']:.3f}", end, e["detail"])
    out.print(events)
    for m in metrics["maneuvers"]:
        start = f"{m['t_start']:.2f}"
        span = f"{start}-{m['t_end']:.2f} s" if m["t_end"] is not None else f"{start} s, open"
        out.print(f"maneuver {m['number']}  {span}  {_verdict(m)}")
