"""The checked parameters of a flight-control block, and the one way a block is built.

A bad parameter raises :class:`~overplot.errors.ModelError` (a ``ValueError``) naming the
block, the parameter, what was expected and what came.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike

from overplot.errors import ModelError
from overplot.lti.statespace import StateSpace


def fail(where: str, param: str, expected: str, value: object) -> ModelError:
    return ModelError(f"{where}: {param} must be {expected}, got {value!r}")


def is_finite_real(value: object) -> bool:
    # bool is a number to Python, but True as a time constant is a mistake, not 1 s
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)


def finite(where: str, param: str, value: float) -> float:
    if not is_finite_real(value):
        raise fail(where, param, "a finite number", value)
    return float(value)


def positive(where: str, param: str, value: float) -> float:
    if not (is_finite_real(value) and value > 0.0):
        raise fail(where, param, "a positive finite number", value)
    return float(value)


def integer(where: str, param: str, value: int, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum:
        raise fail(where, param, f"an integer >= {minimum}", value)
    return int(value)


def choice(where: str, param: str, value: str, allowed: Mapping[str, object]) -> str:
    if not isinstance(value, str) or value not in allowed:
        raise fail(where, param, f"one of {sorted(allowed)}", value)
    return value


def siso(
    name: str,
    io: tuple[str, str],
    matrices: tuple[ArrayLike, ArrayLike, ArrayLike, float],
    states: list[str],
    dt_s: float | None = None,
) -> StateSpace:
    """``io`` is (input, output); ``states`` are suffixes, prefixed with the block name here."""
    if not isinstance(name, str) or not name:
        raise ModelError(f"a block name must be a non-empty string, got {name!r}")
    n = len(states)
    A, B, C, D = (np.asarray(m, dtype=np.float64) for m in matrices)
    return StateSpace(
        A.reshape(n, n), B.reshape(n, 1), C.reshape(1, n), D.reshape(1, 1),
        states=[f"{name}.{s}" for s in states], inputs=[io[0]], outputs=[io[1]], dt_s=dt_s,
    )  # fmt: skip
