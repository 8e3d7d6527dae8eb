"""The compiled F-16 (``f16_kernel``) against the reference lookups of ``tables.py``.

``Axis.cell``, ``Table1D.__call__`` and ``Table2D.__call__`` are the textbook's rule written
in plain Python; the kernel repeats it on packed arrays. Every table is compared at random
points inside and outside its grid and at its breakpoints, where the rule picks neighbours.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from overplot.aircraft import f16_kernel as kernel
from overplot.aircraft.atmosphere import ADC_CONSTANTS, adc
from overplot.aircraft.f16 import thrust_lbf
from overplot.aircraft.tables import Axis, Table1D, Table2D, f16_tables

T = f16_tables()
PACKED = kernel.pack_tables(T)
AXES = {
    kernel.ALPHA: T.alpha, kernel.ELEVATOR: T.elevator, kernel.ABS_BETA: T.abs_beta,
    kernel.BETA: T.beta, kernel.ALTITUDE: T.altitude, kernel.MACH: T.mach,
}  # fmt: skip
AXIS_ROW = {axis.name: row for row, axis in AXES.items()}
TWO_WAY: dict[str, tuple[Table2D, np.ndarray]] = {
    "cx": (T.cx, PACKED.aero2d[kernel.CX]), "cm": (T.cm, PACKED.aero2d[kernel.CM]),
    "cl": (T.cl, PACKED.aero2d[kernel.CL]), "cn": (T.cn, PACKED.aero2d[kernel.CN]),
    "dlda": (T.dlda, PACKED.aero2d[kernel.DLDA]), "dldr": (T.dldr, PACKED.aero2d[kernel.DLDR]),
    "dnda": (T.dnda, PACKED.aero2d[kernel.DNDA]), "dndr": (T.dndr, PACKED.aero2d[kernel.DNDR]),
    "thrust_idle": (T.thrust_idle, PACKED.thrust[kernel.IDLE]),
    "thrust_mil": (T.thrust_mil, PACKED.thrust[kernel.MIL]),
    "thrust_max": (T.thrust_max, PACKED.thrust[kernel.MAX]),
}  # fmt: skip
ONE_WAY: dict[str, tuple[Table1D, np.ndarray]] = {
    "cz": (T.cz, PACKED.aero1d[kernel.CZ]),
    **{d.name: (d, PACKED.aero1d[kernel.DAMP + i]) for i, d in enumerate(T.damp)},
}
UNIT = st.floats(0.0, 1.0)
COMPILING = settings(deadline=None)  # a test's first example compiles or loads the kernel


def _value(axis: Axis, where: float | int) -> float:
    # A point from half a span below the first breakpoint to half a span above the last,
    # or (an int) one of the breakpoints themselves.
    bps = axis.breakpoints
    if isinstance(where, int):
        return bps[where % len(bps)]
    span = bps[-1] - bps[0]
    return bps[0] - 0.5 * span + 2.0 * span * where


POINT = st.one_of(UNIT, st.integers(0, 20))


def _close(computed: float, expected: float, scale: float) -> bool:
    return math.isclose(computed, expected, rel_tol=1e-12, abs_tol=1e-12 * scale)


@pytest.mark.parametrize("row", AXES, ids=[a.name for a in AXES.values()])
@COMPILING
@given(where=POINT)
def test_the_compiled_cell_is_the_axis_rule(row: int, where: float | int) -> None:
    axis = AXES[row]
    value = _value(axis, where)
    k, n, d = kernel.cell(PACKED.axes, row, value)
    expected_k, expected_n, expected_d = axis.cell(value)
    assert (k, n) == (expected_k, expected_n)
    assert _close(d, expected_d, 1.0)


@pytest.mark.parametrize("name", TWO_WAY)
@COMPILING
@given(first=POINT, second=POINT)
def test_the_compiled_two_way_lookup_is_table2d(
    name: str, first: float | int, second: float | int
) -> None:
    table, values = TWO_WAY[name]
    x, y = _value(table.first, first), _value(table.second, second)
    rows = AXIS_ROW[table.first.name], AXIS_ROW[table.second.name]
    computed = kernel.lookup2(PACKED.axes, *rows, values, x, y)
    assert _close(computed, table(x, y), float(np.abs(table.as_array()).max()))


@pytest.mark.parametrize("name", ONE_WAY)
@COMPILING
@given(where=POINT)
def test_the_compiled_one_way_lookup_is_table1d(name: str, where: float | int) -> None:
    table, values = ONE_WAY[name]
    x = _value(table.axis, where)
    computed = kernel.lookup1(PACKED.axes, AXIS_ROW[table.axis.name], values, x)
    assert _close(computed, table(x), float(np.abs(table.as_array()).max()))


@COMPILING
@given(power=st.floats(0.0, 100.0), alt=POINT, mach=POINT)
def test_the_compiled_thrust_blends_the_reference_tables(
    power: float, alt: float | int, mach: float | int
) -> None:
    # THRUST: idle to military below 50 % power, military to maximum above.
    h, m = _value(T.altitude, alt), _value(T.mach, mach)
    mil = T.thrust_mil(h, m)
    if power < 50.0:
        expected = T.thrust_idle(h, m) + (mil - T.thrust_idle(h, m)) * power * 0.02
    else:
        expected = mil + (T.thrust_max(h, m) - mil) * (power - 50.0) * 0.02
    assert _close(thrust_lbf(power, h, m), expected, 30000.0)


@COMPILING
@given(vt=st.floats(50.0, 2000.0), alt=st.floats(-2000.0, 70000.0))
def test_the_compiled_adc_is_the_adc(vt: float, alt: float) -> None:
    air = adc(vt, alt)
    mach, qbar = kernel.adc_mach_qbar(vt, alt, ADC_CONSTANTS)
    assert math.isclose(mach, air.mach, rel_tol=1e-15)
    assert math.isclose(qbar, air.qbar_psf, rel_tol=1e-15)


def test_non_finite_values_stay_inside_the_tables() -> None:
    # The kernel reads its arrays unchecked: NaN and infinities must not index past them.
    for row, axis in AXES.items():
        last = len(axis.breakpoints) - 1
        for value in (math.nan, math.inf, -math.inf):
            k, n, _ = kernel.cell(PACKED.axes, row, value)
            assert 0 <= k <= last and 0 <= n <= last


def _run(code: str, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=False
    )


def test_importing_the_model_compiles_nothing() -> None:
    # Commands that never evaluate the F-16 must not pay for compiling it.
    code = (
        "import overplot.aircraft.f16, overplot.aircraft.f16_kernel as k\n"
        "assert not k.derivatives.signatures and not k.outputs.signatures"
    )
    result = _run(code, dict(os.environ))
    assert result.returncode == 0, result.stderr


def test_without_a_writable_cache_directory_it_compiles_in_memory(tmp_path: Path) -> None:
    # numba refuses cache=True where it can write no cache at all; the model must still work.
    (tmp_path / "uncached.py").write_text(
        "from overplot.aircraft.compiled import compiled\n\n\n"
        "@compiled\ndef twice(x: float) -> float:\n    return 2.0 * x\n"
    )
    (tmp_path / "__pycache__").write_text("")  # a file where numba would put its directory
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["PYTHONPATH"] = str(tmp_path)
    env["XDG_CACHE_HOME"] = str(tmp_path / "uncached.py" / "cache")  # under a file: unusable
    result = _run("import uncached; print(uncached.twice(2.0))", env)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "4.0"
    assert "set NUMBA_CACHE_DIR" in result.stderr
