"""The channels as the page needs them (``GET /api/channels``): the channel-name rule of
``channels``, the unit suffixes of ``units``, the standard channels, and each channel's
title and default display scales, which are the display's own and live here.

The page (``static/js/channels.js``) fetches this once at start and copies none of it.
"""

# ruff: noqa: RUF001  (the channel titles use the Greek letters engineers write)
from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

from overplot.channels import NAME_PATTERN, STANDARD_CHANNELS, SURFACES
from overplot.units import DIMENSIONLESS, UNITS, unit_of

# Titles of the standard channels, as an engineer names them (the unit comes from units.py).
TITLES: Mapping[str, str] = MappingProxyType(
    {
        "alpha_deg": "Angle of attack α",
        "beta_deg": "Sideslip β",
        "q_dps": "Pitch rate q",
        "p_dps": "Roll rate p",
        "r_dps": "Yaw rate r",
        "theta_deg": "Pitch attitude θ",
        "phi_deg": "Bank angle φ",
        "nz_g": "Normal load factor nz",
        "ny_g": "Lateral load factor ny",
        "vt_fps": "True airspeed",
        "mach": "Mach number",
        "alt_ft": "Altitude",
        "qbar_psf": "Dynamic pressure",
        "elevator_deg": "Elevator δe",
        "aileron_deg": "Aileron δa",
        "rudder_deg": "Rudder δr",
        "canard_deg": "Canard δc",
        "flap_deg": "Flaperon δf",
        "strake_deg": "Strake flap δs",
        "stick_pitch_in": "Pitch stick δp",
        "stick_roll_in": "Roll stick",
        "pedal_in": "Rudder pedal",
        "throttle": "Throttle",
    }
)

# Smallest half-range shown about zero on the automatic scale, per unit suffix (in that
# unit): sensor noise on a quiet channel does not fill the panel.
FLOOR_HALF_RANGE: Mapping[str, float] = MappingProxyType(
    {"deg": 1.0, "dps": 2.0, "g": 0.1, "in": 0.5, "fps": 5.0, "ft": 50.0, "psf": 5.0}
)
FLOOR_HALF_RANGE_DEFAULT = 0.01  # other units, and dimensionless channels

# The fixed scale's half-range (about zero) of each standard channel, in its unit, where the
# layout gives none: a maneuver's usual excursion from trim.
FIXED_HALF_RANGE: Mapping[str, float] = MappingProxyType(
    {
        "alpha_deg": 5, "beta_deg": 2, "q_dps": 20, "p_dps": 60, "r_dps": 10, "theta_deg": 10,
        "phi_deg": 30, "nz_g": 2, "ny_g": 0.5, "elevator_deg": 10, "aileron_deg": 10,
        "rudder_deg": 10, "canard_deg": 10, "flap_deg": 10, "strake_deg": 10,
        "stick_pitch_in": 3, "stick_roll_in": 3, "pedal_in": 2, "vt_fps": 50, "alt_ft": 500,
        "mach": 0.05, "qbar_psf": 50, "throttle": 0.2,
    }
)  # fmt: skip
FIXED_HALF_RANGE_DEFAULT = 1.0  # another channel's, in its unit


def describe() -> dict[str, Any]:
    """The body of ``GET /api/channels``."""
    standard = []
    for name in STANDARD_CHANNELS:
        unit = unit_of(name)
        standard.append(
            {
                "name": name,
                "title": TITLES.get(name, name),
                "unit": None if unit is None else unit.suffix,
                "label": "" if unit is None else unit.label,
                "fixed_half_range": FIXED_HALF_RANGE.get(name, FIXED_HALF_RANGE_DEFAULT),
            }
        )
    return {
        "name_pattern": NAME_PATTERN,
        "dimensionless": sorted(DIMENSIONLESS),
        "units": [
            {
                "suffix": u.suffix,
                "quantity": u.quantity,
                "label": u.label,
                "floor_half_range": FLOOR_HALF_RANGE.get(u.suffix, FLOOR_HALF_RANGE_DEFAULT),
            }
            for u in UNITS.values()
        ],
        "floor_half_range_default": FLOOR_HALF_RANGE_DEFAULT,
        "standard": standard,
        "surfaces": list(SURFACES),
        "fixed_half_range_default": FIXED_HALF_RANGE_DEFAULT,
    }
