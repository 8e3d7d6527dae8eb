"""The command's tables on an 80-column terminal: no name or number cut, round-off as 0.

The commands run as a user runs them (a subprocess with COLUMNS=80); every number the tables
print is read back and checked against the same command's ``--json`` output, so a number cut
short or rounded to 0 when it is not round-off fails.
"""

from __future__ import annotations

import io
import json
import math
import os
import re
from typing import Any

import numpy as np
import pytest
from rich.console import Console

from overplot.aircraft.model import FlightCondition, TrimPoint
from overplot.cli.tables import ROUNDOFF, matrix_tables, number, replay_summary, trim_table
from overplot_command import overplot as run_overplot

WIDTH = 80
TRIM = ("f16", "--vt", "502", "--alt", "0", "--xcg", "0.35")


def overplot(*args: str) -> str:
    run = run_overplot(*args, env={**os.environ, "COLUMNS": str(WIDTH)})
    assert run.returncode == 0, run.stderr
    return run.stdout


def assert_fits(text: str, names: list[str]) -> None:
    """Nothing cut, no line past the terminal, every name there whole."""
    assert "…" not in text
    assert max(len(line) for line in text.splitlines()) <= WIDTH
    for name in names:
        assert re.search(rf"(?<!\w){re.escape(name)}(?!\w)", text), name


def assert_shown(shown: str, value: float, *, scale: float, digits: int) -> None:
    """A printed number is the value to ``digits`` significant digits, or 0 for round-off."""
    if shown == "0":
        assert abs(value) < ROUNDOFF * scale or value == 0.0, (shown, value, scale)
    else:
        assert float(shown) == pytest.approx(value, rel=0.6 * 10.0 ** (1 - digits))


def render(draw: Any) -> str:
    out = Console(width=WIDTH, record=True, file=io.StringIO())
    draw(out)
    return out.export_text()


# -- the commands ----------------------------------------------------------------------------
def test_trim_table_shows_every_name_and_number_whole() -> None:
    text = overplot("trim", *TRIM)
    reference = json.loads(overplot("trim", *TRIM, "--json"))
    groups = [reference[k] for k in ("state", "controls", "outputs")]
    assert_fits(text, [name for group in groups for name in group])
    shown: dict[str, str] = {}
    for line in text.splitlines()[1:-1]:  # between the heading and the residual
        tokens = [t for t in line.split() if t not in ("state", "controls", "outputs")]
        shown |= dict(zip(tokens[::2], tokens[1::2], strict=True))
    values = {name: value for group in groups for name, value in group.items()}
    assert set(shown) == set(values)
    for group in groups:
        scale = max(abs(v) for v in group.values())
        for name, value in group.items():
            assert_shown(shown[name], value, scale=scale, digits=6)
    # The round-off the old table cut to "-5.44951e-…": printed as 0 beside throttle 0.14.
    assert abs(values["rudder_deg"]) < 1e-12 and shown["rudder_deg"] == "0"


def parse_matrices(text: str) -> dict[str, dict[tuple[str, str], str]]:
    """Matrix title -> (row, column) -> the printed entry, joining blocks of columns."""
    matrices: dict[str, dict[tuple[str, str], str]] = {}
    title, columns = "", []
    for line in text.splitlines():
        if re.match(r"^[ABCD](, columns \d+-\d+ of \d+)?\s*$", line):
            title = line.split(",")[0].strip()
            matrices.setdefault(title, {})
        elif line.startswith("┃") and title:
            columns = [c.strip() for c in line.strip("┃").split("┃")][1:]
        elif line.startswith("│") and title:
            row, *cells = (c.strip() for c in line.strip("│").split("│"))
            matrices[title] |= {(row, c): v for c, v in zip(columns, cells, strict=True)}
        elif line.startswith("modes"):
            title = ""
    return matrices


def test_linearize_tables_show_every_name_and_number_whole() -> None:
    args = ("linearize", "f16", "--vt", "502", "--alt", "0")  # 13 states: more than fit
    text = overplot(*args)
    reference = json.loads(overplot(*args, "--json"))
    states, inputs, outputs = reference["states"], reference["inputs"], reference["outputs"]
    assert_fits(text, [*states, *inputs, *outputs, "eigenvalue", "zeta"])
    matrices = parse_matrices(text)
    for title, rows, cols in (("A", states, states), ("B", states, inputs),
                              ("C", outputs, states), ("D", outputs, inputs)):  # fmt: skip
        matrix = np.array(reference[title])
        assert len(matrices[title]) == matrix.size, title
        for i, row in enumerate(rows):
            scale = float(np.max(np.abs(matrix[i])))
            for j, col in enumerate(cols):
                assert_shown(matrices[title][row, col], matrix[i, j], scale=scale, digits=5)


def test_the_short_linearization_fits_in_one_table_each() -> None:
    text = overplot(
        "linearize", "f16", "--vt", "502", "--alt", "0",
        "--states", "vt_fps,alpha_rad,theta_rad,q_radps",
    )  # fmt: skip
    assert_fits(text, ["vt_fps", "alpha_rad", "theta_rad", "q_radps", "elevator_deg", "nz_g"])
    assert "columns" not in text


# -- the rules, on tables built here -------------------------------------------------------------
def test_round_off_prints_as_zero_but_a_small_row_keeps_its_numbers() -> None:
    matrix = np.array([[0.3, -5.6e-17], [2.5e-20, -3e-20], [1e-9, 1.0]])
    text = render(
        lambda out: [
            out.print(t) for t in matrix_tables("A", matrix, ("a", "b", "c"), ("x", "y"), out=out)
        ]
    )
    rows = {
        cells[0]: cells[1:]
        for line in text.splitlines()
        if line.startswith("│")
        for cells in [[c.strip() for c in line.strip("│").split("│")]]
    }
    assert rows["a"] == ["0.3", "0"]  # -5.6e-17 beside 0.3: round-off
    assert rows["b"] == ["2.5e-20", "-3e-20"]  # a row of small entries: its own scale
    assert rows["c"] == ["1e-09", "1"]  # 1e-9 of the row's scale is not round-off
    assert number(-5.6e-17, scale=0.3, digits=5) == "0"
    assert number(math.inf, scale=1.0, digits=5) == "inf"


def test_trim_values_too_wide_side_by_side_are_stacked() -> None:
    names = [f"long_state_{i}_rad" for i in range(5)]
    point = TrimPoint(
        aircraft="test",
        condition=FlightCondition(alt_ft=0.0, vt_fps=500.0),
        state={n: -1.234567e-5 * (i + 1) for i, n in enumerate(names)},
        controls={"elevator_deg": -1.234567e-5, "throttle": 1.5e-5},
        outputs={"wide_output_channel_g": -9.87654e-5},
        residual=0.0,
    )
    text = render(lambda out: trim_table(point, out=out))
    assert_fits(text, [*names, "elevator_deg", "throttle", "wide_output_channel_g"])
    assert "-1.23457e-05" in text and "-9.87654e-05" in text


def test_replay_summary_fits_with_long_names_and_details() -> None:
    channel = {"tic": 0.1234, "rms": 1.234e-5, "max_abs": -3.21e-5, "tolerance": 0.5,
               "within_tolerance": False, "noise_rms": 1.234e-6, "excited": True,
               "verdict": "not excited", "spikes_excluded": 0}  # fmt: skip
    names = ["alpha_deg", "nz_sensor_g", "elevator_rate_dps", "stick_pitch_in"]
    metrics = {
        "testpoint": "TP-A-LONG-TEST-POINT-NAME",
        "frames": 1234,
        "init_t": 1.5,
        "sources": {"linear": dict.fromkeys(names, channel),
                    "nonlinear": dict.fromkeys(names, channel)},
        "events": [{"kind": "rate_saturation", "channel": "elevator_rate_dps", "t_start": 18.3,
                    "t_end": None, "detail": "rate limit 60 deg/s " * 4 + "x" * 70}],
        "maneuvers": [{"number": 1, "t_start": 5.0, "t_end": None,
                       "sources": {"linear": dict.fromkeys(names, channel)}}],
    }  # fmt: skip
    text = render(lambda out: replay_summary(metrics, out=out))
    assert_fits(text, [*names, "rate_saturation", "TP-A-LONG-TEST-POINT-NAME", "maneuver"])
    assert "-3.21e-05" in text and "1.23e-05" in text
