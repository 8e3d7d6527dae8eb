"""``overplot campaign``: every flight of a campaign against its prediction, the trend across
the test points, and the planned next points judged (docs/campaign.md)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from overplot.cli.app import JsonOpt, app, fail

if TYPE_CHECKING:
    from overplot.campaign.plan import Campaign
    from overplot.campaign.trend import ModeTrend


MODE_KEY = {"short_period": "SP", "dutch_roll": "DR", "roll": "R"}
"""The next points' table's abbreviations of the modes (printed under it as its key)."""


@app.command()
def campaign(
    file: Annotated[Path, typer.Argument(help="The campaign file, TOML (docs/campaign.md).")],
    out: Annotated[Path, typer.Option("--out", help="The folder for the table, PDF and PNGs.")],
    identify: Annotated[
        bool, typer.Option("--identify", help="Identify the derivatives of every maneuver too.")
    ] = False,
    scheduler: Annotated[
        str | None,
        typer.Option(
            help="An existing Dask cluster's scheduler, tcp://HOST:8786 (default: local);"
            " its workers read the campaign's files at the same paths (a shared file system)."
        ),
    ] = None,
    workers: Annotated[
        int | None, typer.Option(help="Local Dask workers (default 2, or 1 on one core).", min=1)
    ] = None,
    against: Annotated[
        str | None,
        typer.Option(help="The trend's abscissa: mach, qbar_psf or alt_ft (default: the file's)."),
    ] = None,
    live: Annotated[
        bool,
        typer.Option(
            "--live",
            help="Run each flight on the live path (the reference) instead of the batch path.",
        ),
    ] = False,
    nonlinear: Annotated[
        bool,
        typer.Option(
            "--nonlinear/--no-nonlinear",
            help="With the nonlinear prediction, where the aircraft has one (the slow part).",
        ),
    ] = True,
    as_json: JsonOpt = False,
) -> None:
    """Run every flight of a campaign through the engine (on Dask), and the trend to the next
    test points: DIR/campaign.parquet, DIR/campaign.pdf, DIR/png/*.png."""
    from rich.console import Console
    from rich.progress import Progress

    from overplot.bank.bank import ModelBank
    from overplot.campaign.plan import ABSCISSAE, load_campaign
    from overplot.campaign.run import campaign_client, model_bank, run_flights
    from overplot.campaign.table import write_table
    from overplot.campaign.trend import campaign_trends

    plan = load_campaign(file)
    abscissa = against or plan.trend_against
    if abscissa not in ABSCISSAE:
        fail(f"--against: expected one of {', '.join(ABSCISSAE)}, got {abscissa!r}")
    if scheduler is not None and workers is not None:
        fail("--workers is for a local cluster: an existing one (--scheduler) has its own")
    bank = model_bank(plan)
    models = ModelBank(bank)
    try:
        next_cards = {name: models.cards(name) for name in plan.next_points}
    except KeyError as exc:
        fail(f"{file}: next point: {exc.args[0]}")
    with (
        campaign_client(plan, bank, scheduler=scheduler, workers=workers) as client,
        Progress(console=Console(stderr=True), transient=as_json) as progress,
    ):
        task = progress.add_task("flights", total=len(plan.flights))
        rows, runs = run_flights(
            client,
            plan,
            bank,
            identify=identify,
            live=live,
            nonlinear=nonlinear,
            on_done=lambda _name: progress.advance(task),
        )
    trends = campaign_trends(plan, rows, next_cards, abscissa)
    table = write_table(rows, out)
    how = {name: run.how() for name, run in runs.items()}
    from overplot.campaign.plots import write_plots  # matplotlib: seconds, after the run

    pdf, pngs = write_plots(trends, plan.name, out, flights=_listing(plan, how))
    summary = _summary(plan, rows, trends, {"table": table, "pdf": pdf, "png": pngs}, how)
    if as_json:
        typer.echo(json.dumps(summary, indent=1, allow_nan=False))
        return
    _print(plan, trends, summary)


def _finite(value: Any) -> Any:
    return None if isinstance(value, float) and not math.isfinite(value) else value


def _listing(plan: Campaign, how: dict[str, dict[str, Any]]) -> list[str]:
    """One line a flight: its test point, how it ran, its markers (the PDF's first page)."""
    lines = []
    for f in plan.flights:
        h = how[f.name]
        ran = h["path"] + (f" ({h['live_reason']})" if h["live_reason"] else "")
        if h["nonlinear_compiled"] is False:
            ran += "; nonlinear not compiled"
        marks = "; ".join(
            f"{m['t_s']:.1f} s{'' if m['maneuver'] is None else ' M' + str(m['maneuver'])} "
            f"{m['text']}"
            for m in h["markers"]
        )
        lines.append(f"{f.name}  {f.testpoint}  {ran}" + (f"  markers: {marks}" if marks else ""))
    return lines


def _summary(
    plan: Campaign,
    rows: list[dict[str, Any]],
    trends: list[ModeTrend],
    paths: dict[str, Any],
    how: dict[str, dict[str, Any]],
) -> dict[str, Any]:
    maneuvers = {(r["flight"], r["maneuver"]) for r in rows}
    return {
        "campaign": plan.name,
        "against": trends[0].against if trends else plan.trend_against,
        "flights": [
            {
                "name": f.name,
                "maneuvers": len({m for n, m in maneuvers if n == f.name}),
                **how[f.name],
            }
            for f in plan.flights
        ],
        "ran_live": [
            {"flight": n, "why": h["live_reason"]} for n, h in how.items() if h["live_reason"]
        ],
        "nonlinear_not_compiled": [n for n, h in how.items() if h["nonlinear_compiled"] is False],
        "maneuvers": len(maneuvers),
        "rows": len(rows),
        "trends": {
            t.mode: {
                "quantity": t.quantity,
                "points": [
                    {
                        "testpoint": p.testpoint,
                        "x": p.x,
                        "maneuvers": p.n,
                        **{f"{s}_{t.quantity}": _finite(v[0]) for s, v in p.value.items()},
                    }
                    for p in t.points
                ],
                "discrepancy_line": None
                if t.line is None
                else {
                    "intercept": t.line.intercept,
                    "slope": t.line.slope,
                    "s": _finite(t.line.s),
                    "points": t.line.n,
                },
            }
            for t in trends
        },
        "next_points": [{"mode": t.mode, **n.to_dict()} for t in trends for n in t.next_points],
        "flagged": [
            {"mode": t.mode, "testpoint": n.testpoint, "why": n.why}
            for t in trends
            for n in t.next_points
            if n.flagged
        ],
        "files": {
            k: [str(p) for p in v] if isinstance(v, list) else str(v) for k, v in paths.items()
        },
    }


def _print(plan: Campaign, trends: list[ModeTrend], summary: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.table import Table

    out = Console()
    out.print(
        f"{plan.name}: {len(plan.flights)} flights, {summary['maneuvers']} maneuvers, "
        f"trend against {summary['against']}"
    )
    for trend in trends:
        q = trend.quantity
        table = Table(title=f"{trend.mode.replace('_', ' ')} ({q})", title_justify="left")
        for head in (
            "test point",
            trend.against,
            "n",
            "flight",
            "linear",
            "nonlinear",
            "flight-linear",
        ):
            left = head == "test point"  # the names whole: never cut at 80 columns
            table.add_column(head, justify="left" if left else "right", no_wrap=left)
        for p in trend.points:
            cells = [p.value.get(s, (math.nan,))[0] for s in ("flight", "linear", "nonlinear")]
            table.add_row(
                p.testpoint,
                f"{p.x:.3g}",
                str(p.n),
                *(f"{v:.3f}" for v in cells),
                f"{p.value['discrepancy'][0]:+.3f}",
            )
        out.print(table)
    # Eight narrow columns fit 80: the mode abbreviated (the key under it), the point whole,
    # the discrepancy over its interval; the flight's prediction (model + d) is in --json.
    nexts = Table(title="next points", title_justify="left")
    for head in ("point", "mode", "at", "model", "d, 2-sigma", "bound", "limit", ""):
        left = head in ("point", "mode", "")
        nexts.add_column(head, justify="left" if left else "right", no_wrap=head == "point")
    for trend in trends:
        for n in trend.next_points:
            spread = f"\n±{2 * n.sigma:.3f}" if math.isfinite(n.sigma) else ""
            nexts.add_row(
                n.testpoint,
                MODE_KEY[trend.mode],
                f"{n.x:.3g}",
                f"{n.model_value:.3f}",
                f"{n.discrepancy:+.3f}{spread}" if n.flown else "none\nflown",
                f"{n.bound:.3f}",
                f"{n.limit:g}",
                "[bold red]FLAG[/]" if n.flagged else "ok",
            )
    out.print(nexts)
    out.print("  " + ", ".join(f"{k}: {m.replace('_', ' ')}" for m, k in MODE_KEY.items()))
    for name in summary["nonlinear_not_compiled"]:
        out.print(f"{name}: the nonlinear prediction ran without the compiled closed loop")
    for live in summary["ran_live"]:
        out.print(f"{live['flight']}: ran on the live path ({live['why']})")
    for f in summary["flights"]:
        for m in f["markers"]:
            at = "" if m["maneuver"] is None else f" (maneuver {m['maneuver']})"
            out.print(f"{f['name']}: marker at {m['t_s']:.2f} s{at}: {m['text']}")
    for flagged in summary["flagged"]:
        out.print(
            f"[bold red]FLAGGED[/] {flagged['testpoint']} {flagged['mode']}: {flagged['why']}"
        )
    files = summary["files"]
    out.print(f"-> {files['table']}, {files['pdf']}, {len(files['png'])} PNGs")
