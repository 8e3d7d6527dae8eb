"""``overplot campaign`` over two short flights: its table's rows are what ``overplot replay
--metrics-json`` gives for the same files (an independent entry point), the flight condition
is the flight file's own over each maneuver, and the PDF, PNGs and JSON summary are written."""

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.parquet as pq
import pytest

from overplot.campaign.flight import FLIGHT_FIELDS, METRIC_FIELDS
from overplot_command import overplot

from .conftest import FLOWN


@pytest.fixture(scope="module")
def replayed(campaign_folder: Path, local_run: Path) -> dict[str, dict[str, Any]]:
    """Each flight's metrics JSON from ``overplot replay`` against the bank the campaign used."""
    out = {}
    for testpoint, name in FLOWN.items():
        run = overplot("replay", f"flights/{name}", "--models", "bank", "--testpoint", testpoint,
                       "--metrics-json", f"{name}.json", cwd=campaign_folder)  # fmt: skip
        assert run.returncode == 0, run.stderr
        out[testpoint] = json.loads((campaign_folder / f"{name}.json").read_text())
    return out


def _same(a: Any, b: Any) -> bool:
    """Equal, floats to 1e-9 relative: the campaign's batch path equals the live path to its
    rounding (tests/compare/test_batch.py), not bit for bit."""
    if isinstance(a, float) and isinstance(b, float):
        return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12) or (math.isnan(a) and math.isnan(b))
    return bool(a == b)


def test_the_tables_rows_are_replays_metrics(
    local_run: Path, replayed: dict[str, dict[str, Any]]
) -> None:
    rows = pq.read_table(local_run / "campaign.parquet").to_pylist()
    for testpoint, metrics in replayed.items():
        mine = [r for r in rows if r["testpoint"] == testpoint]
        assert {r["maneuver"] for r in mine} == {m["number"] for m in metrics["maneuvers"]}
        for maneuver in metrics["maneuvers"]:
            of = [r for r in mine if r["maneuver"] == maneuver["number"]]
            assert {r["t_start_s"] for r in of} == {maneuver["t_start"]}
            assert {r["t_end_s"] for r in of} == {maneuver["t_end"]}
            expected = {(c, s) for s, per in maneuver["sources"].items() for c in per}
            expected |= {(c, "flight") for c, _ in expected}
            assert {(r["channel"], r["source"]) for r in of} == expected  # one row each
            for row in of:
                if row["source"] == "flight":
                    reference = maneuver["sources"]["linear"][row["channel"]]
                    fields = FLIGHT_FIELDS
                else:
                    reference = maneuver["sources"][row["source"]][row["channel"]]
                    fields = METRIC_FIELDS
                for field in fields:
                    assert _same(row[field], reference[field]), (row, field)


def test_the_condition_is_the_flights_own_over_each_maneuver(
    campaign_folder: Path, local_run: Path
) -> None:
    rows = pq.read_table(local_run / "campaign.parquet").to_pylist()
    for testpoint, name in FLOWN.items():
        data = pq.read_table(campaign_folder / "flights" / name).to_pydict()
        t = np.array(data["t"])
        for row in (r for r in rows if r["testpoint"] == testpoint and r["source"] == "flight"):
            inside = (t >= row["t_start_s"]) & (t <= row["t_end_s"])
            for column, tol in (("mach", 1e-3), ("qbar_psf", 0.5), ("alt_ft", 2.0)):
                assert row[column] == pytest.approx(
                    np.mean(np.array(data[column])[inside]), abs=tol
                )


def test_each_flight_shows_its_modes_and_the_plots_are_written(local_run: Path) -> None:
    rows = pq.read_table(local_run / "campaign.parquet").to_pylist()
    fitted = {
        (r["testpoint"], r["mode"], r["source"]) for r in rows if r["mode_wn_radps"] is not None
    }
    for testpoint in FLOWN:  # x29-demo: pitch maneuvers, and a lateral stick one
        for mode in ("short_period", "roll"):
            assert {(testpoint, mode, s) for s in ("flight", "linear", "nonlinear")} <= fitted
    for r in (r for r in rows if r["mode"] == "roll" and r["mode_wn_radps"] is not None):
        assert r["mode_zeta"] is None and r["mode_tau_s"] == pytest.approx(1 / r["mode_wn_radps"])
    assert (local_run / "campaign.pdf").read_bytes().startswith(b"%PDF")
    pngs = sorted(p.name for p in (local_run / "png").iterdir())
    assert pngs == ["dutch_roll.png", "roll.png", "short_period.png"]
    assert all((local_run / "png" / p).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in pngs)


def test_the_summary_names_the_flights_and_judges_the_next_point(
    local_run: Path, replayed: dict[str, dict[str, Any]]
) -> None:
    summary = json.loads((local_run / "summary.json").read_text())
    assert [f["name"] for f in summary["flights"]] == ["flight-500", "flight-600"]
    assert [f["maneuvers"] for f in summary["flights"]] == [
        len(replayed[t]["maneuvers"]) for t in FLOWN
    ]
    assert summary["maneuvers"] == sum(len(m["maneuvers"]) for m in replayed.values())
    nexts = summary["next_points"]
    assert {n["mode"] for n in nexts} == {"short_period", "dutch_roll", "roll"}
    for n in nexts:
        assert n["testpoint"] == "TP-700"
        assert n["predicted"] == pytest.approx(n["model_value"] + n["discrepancy"])
        if n["mode"] == "roll":
            below = n["bound"] > n["limit"]
        else:  # the damping, and for the Dutch roll zeta times wn (0.35 rad/s, the default)
            product = n["bound"] * n["model_wn_radps"]
            below = n["bound"] < n["limit"] or (n["mode"] == "dutch_roll" and product < 0.35)
        assert n["flagged"] is below and bool(n["why"]) is below
    assert summary["flagged"] == [
        {"mode": n["mode"], "testpoint": n["testpoint"], "why": n["why"]}
        for n in nexts
        if n["flagged"]
    ]


def test_identify_gives_overplot_identifys_estimates(campaign_folder: Path) -> None:
    """With --identify, a pitch maneuver's derivatives are ``overplot identify --json``'s for
    the same file, axis and maneuver (the command's own path through the file)."""
    from overplot.campaign.flight import flight_rows
    from overplot.campaign.plan import Flight

    name = FLOWN["TP-600"]
    flight = Flight("flight-600", campaign_folder / "flights" / name, "TP-600")
    rows = flight_rows(flight, campaign_folder / "bank", identify=True)
    run = overplot("identify", f"flights/{name}", "--models", "bank", "--testpoint", "TP-600",
                   "--axis", "longitudinal", "--maneuver", "1", "--json", cwd=campaign_folder)  # fmt: skip
    assert run.returncode == 0, run.stderr
    estimates = json.loads(run.stdout)["estimates"]
    [row] = [
        r
        for r in rows
        if r["maneuver"] == 1 and r["source"] == "flight" and r["mode_zeta"] is not None
    ]
    assert row["mode"] == "short_period"
    for derivative, value in estimates.items():
        assert row[f"id_{derivative}"] == pytest.approx(value["value"], rel=1e-9)
        assert row[f"id_{derivative}_2sigma"] == pytest.approx(value["bound_2sigma"], rel=1e-9)
