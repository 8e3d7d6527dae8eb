"""The one small interface every nonlinear aircraft model offers, its optional abilities,
and what a trim returns.

The rest of overplot (trim, linearization, the model bank, the simulator) sees an aircraft
only through ``AircraftModel``: named states, controls and output channels, and two pure
functions of (state, control). Nothing changes inside the model while it is evaluated.

An aircraft may offer more: each ability is a Protocol below (``HasOwnTrim``,
``HasSurfaceLimits``, ...), which the aircraft that have it subclass explicitly and the
users test with ``isinstance``. The abilities are properties and methods, never bare
annotations, so that a dataclass aircraft does not take them for fields.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from overplot.aircraft.atmosphere import STANDARD_ATMOSPHERE_RANGE_FT
from overplot.errors import AircraftError
from overplot.lti.card import SurfaceLimits
from overplot.lti.statespace import StateSpace

FloatArray = NDArray[np.float64]

MAX_RATE_RADPS = math.pi
"""The largest turn or pull-up rate a flight condition may ask for: half a turn a second,
beyond any steady turn or pull-up an aircraft flies (a trim past what it can hold says so by
its residual)."""


@runtime_checkable
class AircraftModel(Protocol):
    """A nonlinear 6-DOF aircraft: ``xdot = derivatives(x, u)``, ``y = outputs(x, u)``.

    ``state_names`` carry the textbook's units as suffixes (``vt_fps``, ``alpha_rad``, ...,
    ``pow_pct``); ``control_names`` are ``throttle`` and surface deflections in degrees;
    ``output_names`` are standard channels (``alpha_deg``, ``q_dps``, ``nz_g``, ...).
    """

    @property
    def name(self) -> str: ...

    @property
    def state_names(self) -> tuple[str, ...]: ...

    @property
    def control_names(self) -> tuple[str, ...]: ...

    @property
    def output_names(self) -> tuple[str, ...]: ...

    def derivatives(self, x: FloatArray, u: FloatArray) -> FloatArray:
        """The state derivative at state ``x`` and control ``u`` (same order as the names)."""
        ...

    def outputs(self, x: FloatArray, u: FloatArray) -> FloatArray:
        """The output channels at state ``x`` and control ``u``."""
        ...


@dataclass(frozen=True)
class FlightCondition:
    """A test point's flight condition. Give exactly one of ``vt_fps`` and ``mach``.

    ``turn_rate_radps`` (steady coordinated turn, positive to the right) and
    ``pull_up_radps`` (symmetric pull-up at gamma = 0) are mutually exclusive; neither means
    straight and level.
    """

    alt_ft: float
    vt_fps: float | None = None
    mach: float | None = None
    xcg: float | None = None
    weight_lb: float | None = None
    turn_rate_radps: float = 0.0
    pull_up_radps: float = 0.0

    def __post_init__(self) -> None:
        # The one check of a condition, whoever builds it (the command line, a card, the
        # simulator): trim, linearization and the bank then see only conditions they can fly.
        if (self.vt_fps is None) == (self.mach is None):
            raise AircraftError("give exactly one of vt_fps and mach")
        if self.turn_rate_radps and self.pull_up_radps:
            raise AircraftError("a trim is either a turn or a pull-up, not both")
        low, high = STANDARD_ATMOSPHERE_RANGE_FT
        _check("alt_ft", self.alt_ft, low, high, "the standard atmosphere's range")
        for name in ("vt_fps", "mach", "weight_lb"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0.0):
                raise AircraftError(f"{name} = {value!r}: must be a positive number")
        if self.xcg is not None:
            _check("xcg", self.xcg, 0.0, 1.0, "a fraction of the mean aerodynamic chord")
        for name in ("turn_rate_radps", "pull_up_radps"):
            _check(
                name, getattr(self, name), -MAX_RATE_RADPS, MAX_RATE_RADPS, "half a turn a second"
            )

    @property
    def kind(self) -> str:
        if self.turn_rate_radps:
            return "turn"
        if self.pull_up_radps:
            return "pull-up"
        return "level"


def _check(name: str, value: float, low: float, high: float, what: str) -> None:
    if not (math.isfinite(value) and low <= value <= high):
        raise AircraftError(f"{name} = {value!r}: must be from {low:.6g} to {high:.6g} ({what})")


@dataclass(frozen=True)
class TrimPoint:
    """A trimmed flight condition: the state, the controls, the outputs and the residual.

    ``residual`` is the 2-norm of the trimmed state derivatives (of the states the trim
    constrains), in the states' own units per second.
    """

    aircraft: str
    condition: FlightCondition
    state: dict[str, float]
    controls: dict[str, float]
    outputs: dict[str, float]
    residual: float
    notes: tuple[str, ...] = field(default=())


# -- optional abilities ---------------------------------------------------------------------
@runtime_checkable
class HasOwnTrim(Protocol):
    """An aircraft that trims itself (a JSBSim aircraft, by JSBSim's trim); the others are
    trimmed by ``aircraft.trim.trim``."""

    def trim(self, condition: FlightCondition) -> TrimPoint: ...


@runtime_checkable
class HasOwnLinearization(Protocol):
    """An aircraft that linearizes itself; the others by ``aircraft.linearize.linearize``."""

    def linearize(
        self,
        trim_point: TrimPoint,
        *,
        states: Sequence[str] | None = None,
        inputs: Sequence[str] | None = None,
        outputs: Sequence[str] | None = None,
    ) -> StateSpace: ...


@runtime_checkable
class HasGravity(Protocol):
    """An aircraft whose equations use a gravity of their own (the textbook F-16's 32.17)."""

    @property
    def gravity_fps2(self) -> float: ...


@runtime_checkable
class HasDataRanges(Protocol):
    """An aircraft that says where its data are data (``alpha_deg``, ``mach``, ``alt_ft``, ...:
    (low, high)); outside, its tables extrapolate."""

    @property
    def valid_ranges(self) -> Mapping[str, tuple[float, float]]: ...


@runtime_checkable
class HasSurfaceLimits(Protocol):
    """An aircraft with position (and rate) limits on its controls, by control name."""

    @property
    def limits(self) -> Mapping[str, SurfaceLimits]: ...


@runtime_checkable
class Configurable(Protocol):
    """An aircraft that can be moved to another CG or weight."""

    def with_configuration(
        self, *, xcg: float | None = None, weight_lb: float | None = None
    ) -> AircraftModel: ...


@runtime_checkable
class HasEquilibriumStates(Protocol):
    """An aircraft whose non-rigid-body states have an equilibrium at given controls."""

    def equilibrium_states(self, controls: Mapping[str, float]) -> dict[str, float]: ...


@runtime_checkable
class HasBreakpoints(Protocol):
    """An aircraft that tells where, near a point, each variable's derivatives have kinks."""

    def breakpoints(self, x: FloatArray, u: FloatArray) -> Mapping[str, Sequence[float]]: ...
