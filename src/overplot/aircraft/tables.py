"""The Stevens & Lewis table lookup, and the F-16's aerodynamic and thrust tables.

The textbook (Stevens, Lewis & Johnson, *Aircraft Control and Simulation*, 3rd ed., 2015,
Appendix A; the same routines as the 2nd edition's Table 2.3-1 Fortran) looks every table up
with one rule. For a variable whose breakpoints are evenly spaced by ``step``::

    s = value / step              # breakpoint number, e.g. alpha 0.2 * alpha_deg
    k = trunc(s), clamped to [first + 1, last - 1]
    da = s - k
    l = k + trunc(sign(1.1, da))  # the neighbour on the side of s
    result = A[k] + |da| * (A[l] - A[k])

and the same in the second variable for two-way tables. Inside the grid this is plain
(bi)linear interpolation. Outside it the index is clamped but the fraction is not, so values
are extrapolated linearly from the last two breakpoints, never clamped: the tables are
continuous and piecewise linear everywhere, with kinks only at the interior breakpoints.

The thrust tables use the textbook's own variant (``THRUST``: lower cell index
``trunc(s)`` clamped to ``[0, n - 2]``, fraction ``s - i``): the same interpolation and the
same extrapolation above the top breakpoint; below the first breakpoint (negative altitude)
the first cell is extrapolated too, where the Fortran would read outside its arrays.

The data are the JSON file packaged beside this module (``data/f16_aero_tables.json``), a
transcription of the textbook's DATA statements whose provenance block it carries. Everything
is read once, at first use, into tuples of floats. These classes are the rule's reference
implementation (breakpoints, plots, tests); the model itself looks the same tables up in
compiled code (``f16_kernel``), on arrays packed from them, by the same rule.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from types import MappingProxyType
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

Cell = tuple[int, int, float]
"""A located value: the index ``k`` of its breakpoint, the neighbour ``l`` and ``|da|``.

The value of a one-way table is ``A[k] + |da| * (A[l] - A[k])`` (indices are 0-based).
"""

AxisRule = Literal["textbook", "thrust"]


@dataclass(frozen=True)
class Axis:
    """Evenly spaced breakpoints of one table variable, with the textbook's lookup rule.

    Parameters
    ----------
    name
        The variable, with its unit (``alpha_deg``, ``abs_beta_deg``, ``alt_ft``, ``mach``).
    breakpoints
        The breakpoint values, evenly spaced, each an integer multiple of the spacing.
    rule
        ``"textbook"`` (the aerodynamic tables) or ``"thrust"`` (the engine tables); see the
        module docstring.
    """

    name: str
    breakpoints: tuple[float, ...]
    rule: AxisRule = "textbook"
    step: float = field(init=False)
    """The spacing of the breakpoints, in the axis unit."""
    _offset: int = field(init=False, repr=False)
    _top: int = field(init=False, repr=False)
    _per_step: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        bps = self.breakpoints
        if len(bps) < 2:
            raise ValueError(f"axis {self.name}: at least two breakpoints needed, got {bps}")
        step = bps[1] - bps[0]
        first = bps[0] / step
        if step <= 0 or not math.isclose(first, round(first), abs_tol=1e-12):
            raise ValueError(f"axis {self.name}: breakpoints {bps} are not multiples of {step}")
        for i, bp in enumerate(bps):
            # The textbook's index arithmetic needs breakpoints at integer multiples of step.
            if not math.isclose(bp, (first + i) * step, rel_tol=0.0, abs_tol=1e-12 * step):
                raise ValueError(f"axis {self.name}: breakpoints {bps} are not evenly spaced")
        # Precomputed once: cell() runs in the real-time loop.
        object.__setattr__(self, "step", step)
        object.__setattr__(self, "_offset", round(first))
        object.__setattr__(self, "_top", round(first) + len(bps) - 1)
        # A whole number of steps per unit (Mach's 5 per 0.2) is multiplied, as the textbook
        # does (5*RMACH); other steps (alpha's 5 deg) divide. Either way every breakpoint
        # lands exactly on a whole number, which 0.6/0.2 or 0.2*35 would not.
        per_step = 1.0 / step
        object.__setattr__(
            self,
            "_per_step",
            float(round(per_step))
            if per_step >= 1.0 and math.isclose(per_step, round(per_step), rel_tol=1e-12)
            else 0.0,
        )

    @property
    def lookup_numbers(self) -> tuple[float, float, int, int]:
        """What ``cell`` computes with: whole steps per unit (0.0 when it divides by ``step``
        instead), ``step``, and the breakpoint numbers of the first and last breakpoints.
        The compiled model (``f16_kernel``) repeats ``cell`` with these."""
        return self._per_step, self.step, self._offset, self._top

    @property
    def interior(self) -> tuple[float, ...]:
        """The interior breakpoints: the only values where a table has a kink."""
        return self.breakpoints[1:-1]

    def cell(self, value: float) -> Cell:
        """Locate ``value`` (in the axis unit) by the axis rule; see the module docstring.

        ``s`` is ``value`` times a whole number of steps per unit, or ``value`` divided by the
        spacing (the textbook multiplies by 0.2 for alpha): breakpoints then land on whole
        numbers exactly; the two forms differ by at most one rounding of ``s``.
        """
        offset = self._offset
        top = self._top
        s = value * self._per_step if self._per_step else value / self.step
        k = int(s)  # truncation toward zero, as Fortran INT
        if self.rule == "thrust":
            k = min(max(k, offset), top - 1)
            return k - offset, k - offset + 1, s - k
        k = min(max(k, offset + 1), top - 1)
        da = s - k
        neighbour = k + 1 if da >= 0.0 else k - 1  # k + INT(SIGN(1.1, DA))
        return k - offset, neighbour - offset, abs(da)


@dataclass(frozen=True)
class Table1D:
    """A one-way table ``f(x)`` looked up by the textbook rule (unit of the result: none)."""

    name: str
    axis: Axis
    values: tuple[float, ...]

    def __post_init__(self) -> None:
        if len(self.values) != len(self.axis.breakpoints):
            raise ValueError(
                f"table {self.name}: {len(self.values)} values for "
                f"{len(self.axis.breakpoints)} breakpoints of {self.axis.name}"
            )

    def at(self, cell: Cell) -> float:
        """The value at a cell located by ``self.axis.cell`` (lets tables share a lookup)."""
        k, n, d = cell
        a = self.values
        return a[k] + d * (a[n] - a[k])

    def __call__(self, x: float) -> float:
        """The value at ``x`` (in the unit of ``axis.name``), extrapolated outside the grid."""
        return self.at(self.axis.cell(x))

    def as_array(self) -> NDArray[np.float64]:
        """The values as a read-only numpy array (for plots and vectorized checks)."""
        array = np.array(self.values, dtype=np.float64)
        array.setflags(write=False)
        return array


@dataclass(frozen=True)
class Table2D:
    """A two-way table ``f(x, y)``; ``values[i][j]`` is at ``x = first.breakpoints[i]``,
    ``y = second.breakpoints[j]``. The argument order is the textbook's (``CX(ALPHA, EL)``,
    thrust ``(ALT, MACH)``)."""

    name: str
    first: Axis
    second: Axis
    values: tuple[tuple[float, ...], ...]

    def __post_init__(self) -> None:
        shape = (len(self.first.breakpoints), len(self.second.breakpoints))
        if len(self.values) != shape[0] or any(len(row) != shape[1] for row in self.values):
            raise ValueError(f"table {self.name}: values do not have the shape {shape}")

    def at(self, c1: Cell, c2: Cell) -> float:
        """The value at cells located by ``first.cell`` and ``second.cell``.

        The textbook's order of operations: interpolate in the first variable at both
        neighbours of the second, then between them.
        """
        k, kk, da = c1
        m, n, de = c2
        a = self.values
        t = a[k][m]
        u = a[k][n]
        v = t + da * (a[kk][m] - t)
        w = u + da * (a[kk][n] - u)
        return v + (w - v) * de

    def __call__(self, x: float, y: float) -> float:
        """The value at ``(x, y)`` in the axes' units, extrapolated outside the grid."""
        return self.at(self.first.cell(x), self.second.cell(y))

    def as_array(self) -> NDArray[np.float64]:
        """The values as a read-only numpy array of shape (len(first), len(second))."""
        array = np.array(self.values, dtype=np.float64)
        array.setflags(write=False)
        return array


@dataclass(frozen=True, eq=False)
class F16Tables:
    """The F-16 model's tables (Stevens, Lewis & Johnson 2015, Appendix A; NASA TP-1538).

    Two-way aerodynamic tables take ``(alpha_deg, second)``: elevator in degrees for ``cx``
    and ``cm``; ``|beta|`` in degrees for ``cl`` and ``cn`` (the caller multiplies by the sign
    of beta); signed beta in degrees for the control-power tables ``dlda``, ``dldr``,
    ``dnda``, ``dndr``. ``damp`` holds the nine damping derivatives against alpha, in the
    order of ``damp_names``. Thrust tables (lbf) take ``(alt_ft, mach)``.
    """

    alpha: Axis
    elevator: Axis
    abs_beta: Axis
    beta: Axis
    altitude: Axis
    mach: Axis
    cx: Table2D
    cz: Table1D
    cm: Table2D
    cl: Table2D
    cn: Table2D
    dlda: Table2D
    dldr: Table2D
    dnda: Table2D
    dndr: Table2D
    damp: tuple[Table1D, ...]
    damp_names: tuple[str, ...]
    thrust_idle: Table2D
    thrust_mil: Table2D
    thrust_max: Table2D
    cy_beta_per_deg: float
    cy_aileron: float
    cy_rudder: float
    aileron_norm_deg: float
    rudder_norm_deg: float
    provenance: Mapping[str, Any]


def _axis(name: str, breakpoints: list[float], rule: AxisRule = "textbook") -> Axis:
    return Axis(name, tuple(float(b) for b in breakpoints), rule)


def _transposed(values: list[list[float]]) -> tuple[tuple[float, ...], ...]:
    # JSON rows index the textbook's second argument; the tuples are stored first-argument
    # major so that ``values[i][j]`` reads like the Fortran's A(i, j).
    return tuple(tuple(float(v) for v in column) for column in zip(*values, strict=True))


def _two_way(raw: dict[str, Any], name: str, first: Axis, second: Axis) -> Table2D:
    entry = raw["tables"][name]
    if [float(b) for b in entry["col_breakpoints"]] != list(first.breakpoints):
        raise ValueError(f"table {name}: columns are not the {first.name} breakpoints")
    if [float(b) for b in entry["row_breakpoints"]] != list(second.breakpoints):
        raise ValueError(f"table {name}: rows are not the {second.name} breakpoints")
    return Table2D(name, first, second, _transposed(entry["values"]))


def read_tables_json() -> dict[str, Any]:
    """The packaged ``f16_aero_tables.json`` as parsed JSON (a fresh copy each call)."""
    text = resources.files("overplot.aircraft").joinpath("data/f16_aero_tables.json").read_text()
    parsed: dict[str, Any] = json.loads(text)
    return parsed


@cache
def f16_tables() -> F16Tables:
    """The F-16 tables, read once from the packaged JSON and shared (they are immutable)."""
    raw = read_tables_json()
    tables = raw["tables"]
    alpha = _axis("alpha_deg", tables["CX"]["col_breakpoints"])
    elevator = _axis("elevator_deg", tables["CX"]["row_breakpoints"])
    abs_beta = _axis("abs_beta_deg", tables["CL_roll"]["row_breakpoints"])
    beta = _axis("beta_deg", tables["DLDA"]["row_breakpoints"])
    altitude = _axis("alt_ft", tables["THRUST_MIL"]["col_breakpoints"], "thrust")
    mach = _axis("mach", tables["THRUST_MIL"]["row_breakpoints"], "thrust")
    damp = tables["DAMP"]
    cy = tables["CY"]["coefficients"]
    return F16Tables(
        alpha=alpha,
        elevator=elevator,
        abs_beta=abs_beta,
        beta=beta,
        altitude=altitude,
        mach=mach,
        cx=_two_way(raw, "CX", alpha, elevator),
        cz=Table1D("CZ", alpha, tuple(float(v) for v in tables["CZ"]["values"])),
        cm=_two_way(raw, "CM", alpha, elevator),
        cl=_two_way(raw, "CL_roll", alpha, abs_beta),
        cn=_two_way(raw, "CN", alpha, abs_beta),
        dlda=_two_way(raw, "DLDA", alpha, beta),
        dldr=_two_way(raw, "DLDR", alpha, beta),
        dnda=_two_way(raw, "DNDA", alpha, beta),
        dndr=_two_way(raw, "DNDR", alpha, beta),
        damp=tuple(
            Table1D(label, alpha, tuple(float(v) for v in row))
            for label, row in zip(damp["row_labels"], damp["values"], strict=True)
        ),
        damp_names=tuple(damp["row_labels"]),
        thrust_idle=_two_way(raw, "THRUST_IDL", altitude, mach),
        thrust_mil=_two_way(raw, "THRUST_MIL", altitude, mach),
        thrust_max=_two_way(raw, "THRUST_MAX", altitude, mach),
        cy_beta_per_deg=float(cy["beta_per_deg"]),
        cy_aileron=float(cy["aileron_per_unit_dail"]),
        cy_rudder=float(cy["rudder_per_unit_drdr"]),
        aileron_norm_deg=float(cy["dail_norm_deg"]),
        rudder_norm_deg=float(cy["drdr_norm_deg"]),
        provenance=MappingProxyType(raw["provenance"]),
    )
