"""The one list of unit suffixes, and the conversions between units.

Every physical quantity in overplot carries its unit at the end of its name (``alpha_deg``,
``q_dps``, ``dt_s``). This module is the only place that knows what the suffixes mean;
conversions happen at the boundaries (card load, decode, display) and nowhere else.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Unit:
    """A unit known to overplot: its name suffix, what it measures, and its SI factor."""

    suffix: str
    quantity: str
    si_factor: float  # value_in_si = value * si_factor
    label: str  # for axis labels and tables


_FT_M = 0.3048
_LB_N = 4.4482216152605
_IN_M = 0.0254

UNITS: dict[str, Unit] = {
    u.suffix: u
    for u in (
        Unit("deg", "angle", math.pi / 180.0, "deg"),
        Unit("rad", "angle", 1.0, "rad"),
        Unit("dps", "angular rate", math.pi / 180.0, "deg/s"),
        Unit("radps", "angular rate", 1.0, "rad/s"),
        Unit("dps2", "angular acceleration", math.pi / 180.0, "deg/s²"),
        Unit("radps2", "angular acceleration", 1.0, "rad/s²"),
        Unit("g", "load factor", 9.80665, "g"),
        Unit("fps", "speed", _FT_M, "ft/s"),
        Unit("fps2", "acceleration", _FT_M, "ft/s²"),
        Unit("kt", "speed", 1852.0 / 3600.0, "kt"),
        Unit("mps", "speed", 1.0, "m/s"),
        Unit("ft", "length", _FT_M, "ft"),
        Unit("m", "length", 1.0, "m"),
        Unit("in", "length", _IN_M, "in"),
        Unit("psf", "pressure", _LB_N / _FT_M**2, "lb/ft²"),
        Unit("pa", "pressure", 1.0, "Pa"),
        Unit("lb", "force", _LB_N, "lb"),
        Unit("n", "force", 1.0, "N"),
        Unit("s", "time", 1.0, "s"),
        Unit("ms", "time", 1e-3, "ms"),
        Unit("hz", "frequency", 2.0 * math.pi, "Hz"),  # SI here is rad/s
        Unit("pct", "fraction", 0.01, "%"),
        Unit("frac", "fraction", 1.0, ""),
    )
}

# Each quantity's dimension as exponents of (mass, length, time), the SI base units its
# ``si_factor`` leads to. The angle is dimensionless, as in SI (a rate times a speed is an
# acceleration, a load factor); the load factor is an acceleration (g = 9.80665 m/s²).
DIMENSIONS: dict[str, tuple[int, int, int]] = {
    "angle": (0, 0, 0),
    "angular rate": (0, 0, -1),
    "angular acceleration": (0, 0, -2),
    "load factor": (0, 1, -2),
    "speed": (0, 1, -1),
    "acceleration": (0, 1, -2),
    "length": (0, 1, 0),
    "pressure": (1, -1, -2),
    "force": (1, 1, -2),
    "time": (0, 0, 1),
    "frequency": (0, 0, -1),
    "fraction": (0, 0, 0),
}

# Quantities that are dimensionless by nature and carry no suffix.
DIMENSIONLESS = frozenset({"mach", "throttle", "xcg", "t"})


def unit_of(name: str) -> Unit | None:
    """The unit a name carries in its last ``_suffix``, or None for a dimensionless name.

    Raises ``KeyError`` when the name has a suffix overplot does not know.
    """
    if name in DIMENSIONLESS:
        return None
    _, sep, suffix = name.rpartition("_")
    if not sep or suffix not in UNITS:
        raise KeyError(f"{name!r} carries no known unit suffix (known: {', '.join(sorted(UNITS))})")
    return UNITS[suffix]


def convert(value: float, from_suffix: str, to_suffix: str) -> float:
    """Convert ``value`` between two units of the same quantity."""
    src, dst = UNITS[from_suffix], UNITS[to_suffix]
    if src.quantity != dst.quantity:
        raise ValueError(
            f"cannot convert {src.quantity} ({from_suffix}) to {dst.quantity} ({to_suffix})"
        )
    return value * src.si_factor / dst.si_factor


DEG_PER_RAD = 180.0 / math.pi
RAD_PER_DEG = math.pi / 180.0
