"""A demonstrator like the X-29A (DESIGN.md ``x29like``): the demo's statically unstable
F-16 airframe (``aircraft.demo``, xcg 0.45) pitched by three effectors, as the X-29A was
by its canard, symmetric flaperons and strake flaps.

- ``flap_deg``, the symmetric flaperon, takes the F-16 horizontal tail's role: its tables
  (CX, CM in the elevator column, CZ's elevator term). Positive trailing edge down: nose down.
- ``canard_deg`` (positive leading edge up: nose up) and ``strake_deg`` (positive trailing
  edge down: nose down) add lift and pitching moment linear in their deflection, in the
  compiled kernel's build-up (``f16_kernel``), about the reference CG 0.35 so the kernel's
  moment transfer carries their lift to the aft CG. Their drag and any interference with the
  wing are neglected.

The added effectiveness is an assumption, sized from the X-29A's published geometry scaled
to the F-16's wing (S 300 ft², cbar 11.32 ft): the X-29A's canard is about 0.20 of its wing
area (37 of 185 ft²) and its quarter chord about 2 mean chords ahead of the CG; with a
low-aspect-ratio surface's lift slope of 0.045 per degree that gives CL 0.009 and Cm 0.018
per degree of canard. Each strake flap is a small trailing-edge flap, about 0.04 of the wing
area, some 1.5 chords aft of the CG, lifting 0.03 per degree of its own area: CL 0.0012 and
Cm -0.0018 per degree.

Trim: the three effectors move together by the pitch gang ``PITCH_GANG`` (the flight-control
system's schedule, ``fcs.x29like``), so the trim has one pitch unknown, as on the X-29A (whose
trim schedule set canard against flaperon), and the control law's equilibrium commands it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from types import MappingProxyType
from typing import ClassVar

import numpy as np

from overplot.aircraft.demo import DEMO_XCG, DemoAircraft
from overplot.aircraft.f16 import SURFACE_LIMITS as F16_LIMITS
from overplot.aircraft.model import FlightCondition, FloatArray, HasOwnTrim, TrimPoint
from overplot.lti.card import SurfaceLimits

CONTROL_NAMES = ("throttle", "flap_deg", "aileron_deg", "rudder_deg", "canard_deg", "strake_deg")
PITCH_EFFECTORS = ("canard_deg", "flap_deg", "strake_deg")
PITCH_GANG: Mapping[str, float] = MappingProxyType(
    {"canard_deg": -0.27, "flap_deg": 0.4, "strake_deg": 0.25}
)
"""Degrees of each effector per degree of the pitch law's nose-down command. Canard against
flaperon and strake, as the X-29A's: their lifts nearly cancel and their moments add. At 600
ft/s and 10,000 ft the pitch acceleration per degree of command is then 0.175 rad/s², the
demo elevator's 0.170, so the demo's control law suits it."""

CL_CANARD_PER_DEG, CM_CANARD_PER_DEG = 0.009, 0.018
CL_STRAKE_PER_DEG, CM_STRAKE_PER_DEG = 0.0012, -0.0018

_ELEVATOR = F16_LIMITS["elevator_deg"]
SURFACE_LIMITS: Mapping[str, SurfaceLimits] = MappingProxyType(
    {
        "throttle": F16_LIMITS["throttle"],
        "flap_deg": _ELEVATOR,  # the F-16 tail's limits and its 60 deg/s
        "aileron_deg": F16_LIMITS["aileron_deg"],
        "rudder_deg": F16_LIMITS["rudder_deg"],
        # Assumed: the X-29A canard's +30/-60 deg travel, and a much slower actuator than the
        # flaperon's (a larger surface): a 3-inch stick rap of 0.1 s asks the canard for about
        # 17 deg/s, past this limit, and the strake and flap for under half of theirs, while a
        # half-inch doublet asks for 7 deg/s. So the rap saturates the canard's rate first.
        "canard_deg": SurfaceLimits(min=-60.0, max=30.0, rate_dps=15.0),
        "strake_deg": SurfaceLimits(min=-30.0, max=30.0, rate_dps=40.0),
    }
)


@dataclass(frozen=True)
class X29Like(DemoAircraft, HasOwnTrim):
    """The demo airframe with canard, flaperon and strake-flap pitch control (6 controls)."""

    kernel_controls: ClassVar[tuple[str, ...]] = CONTROL_NAMES
    xcg: float = DEMO_XCG

    @property
    def name(self) -> str:
        return "x29like"

    @property
    def control_names(self) -> tuple[str, ...]:
        return CONTROL_NAMES

    @property
    def limits(self) -> Mapping[str, SurfaceLimits]:
        return SURFACE_LIMITS

    @property
    def added_effectiveness(self) -> tuple[float, float, float, float]:
        return (CL_CANARD_PER_DEG, CM_CANARD_PER_DEG, CL_STRAKE_PER_DEG, CM_STRAKE_PER_DEG)

    def breakpoints(self, x: FloatArray, u: FloatArray) -> dict[str, tuple[float, ...]]:
        """The F-16's, the flaperon in the elevator's column; canard and strake are linear."""
        kinks = super().breakpoints(x, u)
        kinks["flap_deg"] = kinks.pop("elevator_deg")
        return kinks

    def trim(self, condition: FlightCondition) -> TrimPoint:
        """overplot's trim with the pitch effectors ganged (``PITCH_GANG``): one pitch unknown."""
        from overplot.aircraft.trim import trim

        view = _GangedTrim(**{f.name: getattr(self, f.name) for f in fields(self) if f.init})
        point = trim(view, condition)
        controls = view.expanded(point.controls)
        return replace(point, controls={n: controls[n] for n in CONTROL_NAMES})


@dataclass(frozen=True)
class _GangedTrim(X29Like):
    """The aircraft as trim sees it: the F-16's four controls, ``flap_deg`` moving the canard
    and strake flap with it by ``PITCH_GANG``. Its flap limits are those the three effectors
    allow together."""

    @property
    def control_names(self) -> tuple[str, ...]:
        return ("throttle", "flap_deg", "aileron_deg", "rudder_deg")

    @property
    def limits(self) -> Mapping[str, SurfaceLimits]:
        low, high = -np.inf, np.inf  # of the command, then of the flap
        for surface, gain in PITCH_GANG.items():
            limit = SURFACE_LIMITS[surface]
            ends = sorted((limit.min / gain, limit.max / gain))
            low, high = max(low, ends[0]), min(high, ends[1])
        low, high = low * PITCH_GANG["flap_deg"], high * PITCH_GANG["flap_deg"]
        return {**SURFACE_LIMITS, "flap_deg": SurfaceLimits(min=low, max=high, rate_dps=None)}

    def expanded(self, controls: Mapping[str, float]) -> dict[str, float]:
        per_command = controls["flap_deg"] / PITCH_GANG["flap_deg"]
        return {**controls, **{s: g * per_command for s, g in PITCH_GANG.items()}}

    def _full(self, u: FloatArray) -> FloatArray:
        c = self.expanded(dict(zip(self.control_names, np.asarray(u).tolist(), strict=True)))
        return np.array([c[n] for n in CONTROL_NAMES], dtype=np.float64)

    def derivatives(self, x: FloatArray, u: FloatArray) -> FloatArray:
        return super().derivatives(x, self._full(u))

    def outputs(self, x: FloatArray, u: FloatArray) -> FloatArray:
        return super().outputs(x, self._full(u))
