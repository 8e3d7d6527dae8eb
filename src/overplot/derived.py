"""Derived channels: an expression over channels (``nz_g - 1``, ``q_dps * vt_fps / 1689``)
under a name that states its unit (``nz_minus_1_g``), checked once and evaluated safely.

The expression is parsed by Python's ``ast`` and every node is held to a whitelist: numbers,
channel names, ``+ - * /``, ``**`` with a whole-number exponent, unary signs, ``abs()`` and
``sqrt()``. Anything else (a call of any other name, an attribute, a subscript, a string, a
lambda: ``__import__('os')``) is refused before anything runs; the tree is then evaluated by
our own walk with numpy, never by ``eval``. The same walk works out the expression's unit
with the dimensions of ``units.DIMENSIONS``: a sum of two units of different dimension
(``alpha_deg + q_dps``) or of one dimension but different scale (``alpha_deg + beta_rad``) is
refused, and so is a stated unit that does not follow from the expression. A bare number
in a sum takes the other side's unit (``nz_g - 1`` is in g); in a product it may carry a
conversion (``/ 1689``), so only the dimension of such a product is checked, not its scale.
"""

from __future__ import annotations

import ast
import math
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from overplot.channels import validate_name
from overplot.errors import ChannelNameError, OverplotError
from overplot.units import DIMENSIONS, UNITS, Unit

MAX_EXPRESSION_CHARS = 200
MAX_NODES = 64
FUNCTIONS = ("abs", "sqrt")
_ALLOWED = "numbers, channel names, + - * / ** (whole exponents), abs() and sqrt()"

Value = Any  # a float or a numpy array of floats


class DerivedError(OverplotError, ValueError):
    """An expression or a derived channel's name that is refused (the message says why)."""


@dataclass(frozen=True)
class _Dim:
    """The unit of a subexpression: its dimension, its SI factor, and whether that factor is
    known (no number folded into a product) or the expression is a bare number."""

    exps: tuple[int, int, int]
    scale: float
    exact: bool = True
    number: bool = False


_NUMBER = _Dim((0, 0, 0), 1.0, exact=False, number=True)


def _exps(values: Any) -> tuple[int, int, int]:
    a, b, c = (int(v) for v in values)
    return (a, b, c)


def _dim_of(unit: Unit | None) -> _Dim:
    if unit is None:
        return _Dim((0, 0, 0), 1.0)
    return _Dim(DIMENSIONS[unit.quantity], unit.si_factor)


def describe(dim: _Dim) -> str:
    """A unit in words: its label where one of ``UNITS`` is it, else its quantity, else the
    SI base units."""
    for unit in UNITS.values():
        d = _dim_of(unit)
        if d.exps == dim.exps and (not dim.exact or math.isclose(d.scale, dim.scale)):
            return unit.suffix if dim.exact else unit.quantity
    if dim.exps == (0, 0, 0):
        return "dimensionless"
    parts = [f"{b}^{e}" for b, e in zip(("kg", "m", "s"), dim.exps, strict=True) if e]
    return " ".join(parts)


_BINARY: dict[type[ast.operator], Callable[[Value, Value], Value]] = {
    ast.Add: np.add,
    ast.Sub: np.subtract,
    ast.Mult: np.multiply,
    ast.Div: np.true_divide,  # numpy's: a division by zero is inf, never an exception
    ast.Pow: np.power,
}
_CALLS: dict[str, Callable[[Value], Value]] = {"abs": np.abs, "sqrt": np.sqrt}


@dataclass(frozen=True)
class Derived:
    """A derived channel: ``name`` (its unit the name's suffix), ``expression``, and the
    channels it reads."""

    name: str
    expression: str
    reads: tuple[str, ...]
    _tree: ast.expr

    def evaluate(self, values: Mapping[str, Value]) -> Value:
        """The expression over ``values`` (floats or numpy arrays, by channel name); NaN
        where a channel it reads is missing, and where it divides by zero."""
        with np.errstate(all="ignore"):
            return _evaluate(self._tree, values)

    def as_dict(self) -> dict[str, str]:
        return {"name": self.name, "expression": self.expression}


def parse(name: str, expression: str, channels: Collection[str]) -> Derived:
    """Check ``expression`` over the known ``channels`` and its stated unit (``name``'s
    suffix, by the channel-name rule); returns the derived channel.

    Raises
    ------
    DerivedError
        One line naming what is wrong: the name, an unknown channel, a construct not
        allowed, a sum of different units, a stated unit that does not follow.
    """
    try:
        stated = validate_name(name)
    except ChannelNameError as exc:
        raise DerivedError(f"derived channel name: {exc}") from None
    if name in channels:
        raise DerivedError(f"{name!r} is a channel already; name the derived channel otherwise")
    if not isinstance(expression, str) or not expression.strip():
        raise DerivedError(f"the expression of {name!r} is empty")
    if len(expression) > MAX_EXPRESSION_CHARS:
        raise DerivedError(
            f"the expression has {len(expression)} characters, over {MAX_EXPRESSION_CHARS}"
        )
    try:
        tree = ast.parse(expression.strip(), mode="eval").body
    except SyntaxError as exc:
        raise DerivedError(f"{expression!r} is not an expression: {exc.msg}") from None
    except (RecursionError, MemoryError, ValueError):
        raise DerivedError(f"{expression!r} is nested too deeply") from None
    if sum(1 for _ in ast.walk(tree)) > MAX_NODES:
        raise DerivedError(f"{expression!r} is too long (over {MAX_NODES} terms)")
    reads: list[str] = []
    dim = _Checker(expression, channels, reads).check(tree)
    if dim.number:
        raise DerivedError(f"{expression!r} reads no channel")
    want = _dim_of(stated)
    if want.exps != dim.exps or (dim.exact and not math.isclose(want.scale, dim.scale)):
        raise DerivedError(
            f"{name!r} states its unit as {stated.suffix if stated else 'none'}"
            f" ({stated.quantity if stated else 'dimensionless'}), but {expression!r} is in"
            f" {describe(dim)}"
        )
    return Derived(name, expression.strip(), tuple(dict.fromkeys(reads)), tree)


class _Checker:
    """The whitelist and the unit of each node, in one walk."""

    def __init__(self, expression: str, channels: Collection[str], reads: list[str]) -> None:
        self.expression = expression
        self.channels = channels
        self.reads = reads

    def check(self, node: ast.expr) -> _Dim:
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool) or not isinstance(node.value, int | float):
                raise DerivedError(f"{node.value!r} is not allowed: only {_ALLOWED}")
            return _NUMBER
        if isinstance(node, ast.Name):
            return self._channel(node.id)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
            return self.check(node.operand)
        if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
            return self._binary(node)
        if (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and node.func.id in _CALLS
            and len(node.args) == 1
            and not node.keywords
        ):
            arg = self.check(node.args[0])
            if node.func.id == "abs":
                return arg
            if any(e % 2 for e in arg.exps):
                raise DerivedError(f"sqrt of {describe(arg)} has no unit")
            return _Dim(
                _exps(e // 2 for e in arg.exps), math.sqrt(arg.scale), arg.exact, arg.number
            )
        what = ast.get_source_segment(self.expression, node) or type(node).__name__
        raise DerivedError(f"{what!r} is not allowed in a derived channel: only {_ALLOWED}")

    def _channel(self, name: str) -> _Dim:
        if name in _CALLS:
            raise DerivedError(f"{name} is a function: write {name}(...)")
        if name not in self.channels:
            raise DerivedError(
                f"unknown channel {name!r} (the channels: {', '.join(sorted(self.channels))})"
            )
        self.reads.append(name)
        return _dim_of(validate_name(name))

    def _binary(self, node: ast.BinOp) -> _Dim:
        left = self.check(node.left)
        if isinstance(node.op, ast.Pow):
            n = _whole_exponent(node.right)
            if n is None:
                raise DerivedError("an exponent must be a whole number (x ** 2)")
            return _Dim(
                _exps(e * n for e in left.exps),
                left.scale**n,
                left.exact,
                left.number,
            )
        right = self.check(node.right)
        if isinstance(node.op, ast.Add | ast.Sub):
            if left.number or right.number:
                return right if left.number else left
            sign = "+" if isinstance(node.op, ast.Add) else "-"
            exact = left.exact and right.exact
            if left.exps != right.exps or (exact and not math.isclose(left.scale, right.scale)):
                a = ast.get_source_segment(self.expression, node.left)
                b = ast.get_source_segment(self.expression, node.right)
                raise DerivedError(
                    f"{a} {sign} {b}: cannot {'add' if sign == '+' else 'subtract'} "
                    f"{describe(right)} {'to' if sign == '+' else 'from'} {describe(left)}"
                )
            return _Dim(left.exps, left.scale, exact)
        k = 1 if isinstance(node.op, ast.Mult) else -1
        if left.number and right.number:
            return _NUMBER
        return _Dim(
            _exps(a + k * b for a, b in zip(left.exps, right.exps, strict=True)),
            left.scale * right.scale**k,
            exact=not (left.number or right.number) and left.exact and right.exact,
        )


def _whole_exponent(node: ast.expr) -> int | None:
    sign = 1
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        sign, node = -1, node.operand
    if (
        isinstance(node, ast.Constant)
        and isinstance(node.value, int)
        and not isinstance(node.value, bool)
    ):
        return sign * node.value if abs(node.value) <= 4 else None
    return None


def _evaluate(node: ast.expr, values: Mapping[str, Value]) -> Value:
    """A tree ``parse`` accepted, over ``values``."""
    if isinstance(node, ast.Constant):
        return float(node.value)  # type: ignore[arg-type]  # parse let only numbers in
    if isinstance(node, ast.Name):
        return values.get(node.id, math.nan)
    if isinstance(node, ast.UnaryOp):
        inner = _evaluate(node.operand, values)
        return -inner if isinstance(node.op, ast.USub) else inner
    if isinstance(node, ast.BinOp):
        left = _evaluate(node.left, values)
        return _BINARY[type(node.op)](left, _evaluate(node.right, values))
    assert isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
    return _CALLS[node.func.id](_evaluate(node.args[0], values))
