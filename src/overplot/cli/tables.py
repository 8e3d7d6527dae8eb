"""Readable terminal tables for the command line (``--json`` is the form for scripts)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from rich.console import Console
from rich.table import Table

from overplot.aircraft.model import TrimPoint
from overplot.lti.statespace import StateSpace

console = Console()


def _values_table(title: str, values: dict[str, float]) -> Table:
    table = Table(title=title, title_justify="left", show_header=False, box=None, pad_edge=False)
    table.add_column("name", style="bold", no_wrap=True)

    table.add_column("value", justify="right", no_wrap=True)
    for name, value in values.items():
        table.add_row(name, f"{value:.6g}")
    return table


def trim_table(point: TrimPoint) -> None:
    condition = ", ".join(f"{k} {v:g}" for k, v in vars(point.condition).items() if v)
    console.print(f"[bold]{point.aircraft}[/] trimmed ({point.condition.kind}): {condition}")
    grid = Table.grid(padding=(0, 4))
    grid.add_row(
        _values_table("state", point.state),
        _values_table("controls", point.controls),
        _values_table("outputs", point.outputs),
    )
    console.print(grid)
    console.print(f"residual |xdot| = {point.residual:.3e}")


def _matrix_table(
    title: str, matrix: np.ndarray, rows: tuple[str, ...], cols: tuple[str, ...]
) -> Table:
    table = Table(title=title, title_justify="left")
    table.add_column("")
    for col in cols:
        table.add_column(col, justify="right")
    for name, row in zip(rows, matrix, strict=True):
        table.add_row(name, *(f"{v:.5g}" for v in row))
    return table


def modes_table(model: StateSpace) -> Table:
    """Eigenvalues with natural frequency and damping ratio, one row per mode."""
    table = Table(title="modes", title_justify="left")
    for col in ("eigenvalue", "wn (rad/s)", "zeta", "period (s)", "time to half/double (s)"):
        table.add_column(col, justify="right")
    poles = sorted(model.poles(), key=lambda s: (abs(s), s.imag))
    for s in poles:
        if s.imag < -1e-12:
            continue  # one row for a complex pair
        wn = abs(s)
        zeta = -s.real / wn if wn > 0 else float("nan")
        period = 2 * math.pi / s.imag if s.imag > 1e-12 else float("nan")
        half = math.log(2) / abs(s.real) if abs(s.real) > 1e-12 else float("inf")
        label = f"{s.real:.4g} ± {s.imag:.4g}j" if s.imag > 1e-12 else f"{s.real:.4g}"
        table.add_row(
            label,
            f"{wn:.4g}",
            f"{zeta:.4g}",
            f"{period:.4g}",
            f"{'double ' if s.real > 0 else ''}{half:.4g}",
        )
    return table


def linear_model_tables(model: StateSpace, point: TrimPoint) -> None:
    condition = ", ".join(f"{k} {v:g}" for k, v in vars(point.condition).items() if v)
    console.print(f"[bold]{point.aircraft}[/] linearized about {condition} (continuous time)")
    console.print(_matrix_table("A", model.A, model.states, model.states))
    console.print(_matrix_table("B", model.B, model.states, model.inputs))
    console.print(_matrix_table("C", model.C, model.outputs, model.states))
    console.print(_matrix_table("D", model.D, model.outputs, model.inputs))
    console.print(modes_table(model))


def replay_summary(metrics: dict[str, Any]) -> None:
    """The agreement of each channel over the run, the events, and each maneuver's verdict."""
    init = metrics["init_t"]
    console.print(
        f"[bold]{metrics['testpoint']}[/]: {metrics['frames']} paired frames, initialized at "
        + (f"{init:.3f} s" if init is not None else "never (no trimmed stretch found)")
    )
    for source, channels in metrics["sources"].items():
        table = Table(title=f"agreement, {source} prediction, whole run", title_justify="left")
        for col in ("channel", "Theil U", "rms", "max |err|", "tolerance", "within"):
            table.add_column(col, justify="right" if col != "channel" else "left")
        for channel, m in channels.items():
            banded = m["tolerance"] is not None
            ok = ("[green]yes[/]" if m["within_tolerance"] else "[red]no[/]") if banded else ""
            band = f"{m['tolerance']:.3g}" if banded else "none"
            table.add_row(
                channel, f"{m['tic']:.3f}", f"{m['rms']:.3g}", f"{m['max_abs']:.3g}", band, ok
            )
        console.print(table)
    events = Table(title="events", title_justify="left")
    for col in ("kind", "channel", "start (s)", "end (s)", "detail"):
        events.add_column(col)
    for e in metrics["events"]:
        end = "" if e["t_end"] is None else f"{e['t_end']:.3f}"
        events.add_row(e["kind"], e["channel"], f"{e['t_start']:.3f}", end, e["detail"])
    console.print(events)
    for m in metrics["maneuvers"]:
        linear = m["sources"].get("linear", {})
        failing = [c for c, v in linear.items() if not v["within_tolerance"]]
        verdict = (
            "[green]agrees[/]"
            if not failing
            else f"[red]outside tolerance: {', '.join(failing)}[/]"
        )
        end = "…" if m["t_end"] is None else f"{m['t_end']:.2f}"
        console.print(f"maneuver {m['number']}  {m['t_start']:.2f}-{end} s  {verdict}")
