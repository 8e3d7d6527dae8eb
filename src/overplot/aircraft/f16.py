"""The Stevens & Lewis F-16: the classic nonlinear 6-DOF model with its engine lag.

Stevens, Lewis & Johnson, *Aircraft Control and Simulation*, 3rd ed. (2015), Section 3.5
and Appendix A; aerodynamic data from NASA TP-1538 (Nguyen et al., 1979). The state equations
are the textbook's flat-Earth body-axis equations in (vt, alpha, beta) form; the tables,
the air-data computer and the engine model are those of the packaged reference data
(``data/f16_aero_tables.json``, ``data/f16_model_constants.json``).

The equations are evaluated by compiled code, ``f16_kernel`` (numba; why, and when it
compiles, is said there); this module holds the model's interface, data and configuration,
and checks what goes in.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from importlib import resources
from types import MappingProxyType
from typing import Any, ClassVar, Literal

import numpy as np

from overplot.aircraft import f16_kernel as kernel
from overplot.aircraft.atmosphere import (
    ADC_CONSTANTS,
    ADC_TEMPERATURE_CAP_ALT_FT,
    adc_alt_ft_at_mach,
    adc_speed_of_sound_fps,
)
from overplot.aircraft.f16_kernel import power_rate as power_rate
from overplot.aircraft.f16_kernel import tgear as tgear
from overplot.aircraft.model import (
    Configurable,
    FloatArray,
    HasBreakpoints,
    HasDataRanges,
    HasEquilibriumStates,
    HasGravity,
    HasSurfaceLimits,
)
from overplot.aircraft.tables import f16_tables
from overplot.aircraft.transonic import NO_SHIFT, TransonicLaw
from overplot.errors import AircraftError
from overplot.lti.card import SurfaceLimits
from overplot.units import DEG_PER_RAD

MassModel = Literal["textbook_rounded", "textbook_exact"]

STATE_NAMES = (
    "vt_fps", "alpha_rad", "beta_rad", "phi_rad", "theta_rad", "psi_rad",
    "p_radps", "q_radps", "r_radps", "pn_ft", "pe_ft", "alt_ft", "pow_pct",
)  # fmt: skip
CONTROL_NAMES = ("throttle", "elevator_deg", "aileron_deg", "rudder_deg")
OUTPUT_NAMES = (
    "alpha_deg", "beta_deg", "p_dps", "q_dps", "r_dps", "theta_deg", "phi_deg",
    "nz_g", "ny_g", "nz_sensor_g", "ny_sensor_g", "vt_fps", "mach", "alt_ft", "qbar_psf",
)  # fmt: skip


def _constants() -> dict[str, Any]:
    text = (
        resources.files("overplot.aircraft").joinpath("data/f16_model_constants.json").read_text()
    )
    parsed: dict[str, Any] = json.loads(text)
    return parsed


_C = _constants()
_GEOMETRY = _C["geometry"]
_ROUNDED = _C["mass_inertia"]["aerobench_rounded"]
_EXACT = _C["mass_inertia"]["textbook3_fortran"]
_T = f16_tables()
_S = float(_GEOMETRY["S_ft2"])
_B = float(_GEOMETRY["b_ft"])
_CBAR = float(_GEOMETRY["cbar_ft"])
_XCGR = float(_GEOMETRY["xcgr_frac_cbar"])
_G = float(_ROUNDED["g_ft_s2"])
_RTOD = float(_ROUNDED["rtod"])  # the textbook's 57.29578, used for the table lookups
_C19 = tuple(float(_ROUNDED[k]) for k in ("c1", "c2", "c3", "c4", "c5", "c6", "c7", "c8", "c9"))
_C19 = (*_C19, float(_ROUNDED["he_slug_ft2_per_s"]))
_AXX, _AYY, _AZZ, _AXZ, _HX = (
    float(_EXACT[k]) for k in ("AXX", "AYY", "AZZ", "AXZ", "HX_slug_ft2_per_s")
)
_INERTIA = (  # the inertias, then the textbook's XPQ, GAM, XQR, ZPQ, YPR (sixdof.f)
    _AXX, _AYY, _AZZ, _AXZ, _HX,
    _AXZ * (_AXX - _AYY + _AZZ),
    _AXX * _AZZ - _AXZ**2,
    _AZZ * (_AZZ - _AYY) + _AXZ**2,
    (_AXX - _AYY) * _AXX + _AXZ**2,
    _AZZ - _AXX,
)  # fmt: skip


def _aircraft_scalars() -> FloatArray:
    # The kernel's scalars without a configuration (NaN there until F16 fills it).
    k = kernel
    scalars = np.full(k.SCALARS, np.nan)
    scalars[[k.S_FT2, k.B_FT, k.CBAR_FT, k.XCGR]] = _S, _B, _CBAR, _XCGR
    scalars[[k.G_FPS2, k.RTOD, k.DEG_PER_RAD]] = _G, _RTOD, DEG_PER_RAD
    scalars[[k.CY_BETA_PER_DEG, k.CY_AILERON, k.CY_RUDDER]] = (
        _T.cy_beta_per_deg, _T.cy_aileron, _T.cy_rudder
    )  # fmt: skip
    scalars[[k.AILERON_NORM_DEG, k.RUDDER_NORM_DEG]] = _T.aileron_norm_deg, _T.rudder_norm_deg
    scalars[k.C1_TO_HE : k.INERTIA] = _C19
    scalars[k.INERTIA : k.ADC] = _INERTIA
    scalars[k.ADC :] = ADC_CONSTANTS
    return scalars


_AIRCRAFT_SCALARS = _aircraft_scalars()
_TABLES = kernel.pack_tables(_T)


# -- the engine (the textbook's TGEAR, PDOT, RTAU, THRUST; tgear and power_rate above) -----


def thrust_lbf(power_pct: float, alt_ft: float, mach: float) -> float:
    """Installed thrust (lbf): THRUST, idle-military below 50 % power, military-maximum
    above, each bilinear in altitude and Mach (linearly extrapolated outside)."""
    return kernel.thrust_lbf(power_pct, alt_ft, mach, _TABLES.axes, _TABLES.thrust)


@dataclass(frozen=True)
class F16(
    Configurable,
    HasBreakpoints,
    HasDataRanges,
    HasEquilibriumStates,
    HasGravity,
    HasSurfaceLimits,
):
    """The Stevens & Lewis F-16 nonlinear model (13 states, 4 controls).

    Parameters
    ----------
    xcg
        Centre of gravity, fraction of the mean aerodynamic chord (reference 0.35; aft of
        it the aircraft is less stable).
    weight_lb
        None for the textbook's mass model (below); a weight in lbf selects the exact
        equations with mass ``weight_lb / g``.
    sensor_station_ft
        How far ahead of the CG (along body x) the accelerometer of ``nz_sensor_g`` and
        ``ny_sensor_g`` sits; 15 ft is the pilot station of the published ports.
    mass_model
        ``"textbook_rounded"``: the textbook's rounded constants ``rm = 1.57e-3`` 1/slug and
        moment-equation coefficients ``c1..c9`` (with ``he = 160`` slug ft²/s), as printed
        and as coded in the published ports (``model_constants.json``, ``mass_inertia.
        aerobench_rounded``): the only ones that reproduce the check case of Stevens, Lewis
        & Johnson (2015) Table 3.5-2 to 1e-7 (``rm`` implies 20,490 lb).
        ``"textbook_exact"``: the moment equations with the inertias AXX = 9496,
        AYY = 55814, AZZ = 63100, AXZ = 982 slug ft² and mass weight/g (20,500 lb unless
        ``weight_lb`` is given). Giving ``weight_lb`` implies ``"textbook_exact"``: the
        rounded constants hold for one weight only. The inertias do not scale with weight
        (the reference has no data for that).
    transonic
        The simulator's transonic truth (``aircraft.transonic``): ``NO_SHIFT``, the
        textbook's airframe, unless a simulator asks for another.

    Notes
    -----
    States (textbook units): ``vt_fps, alpha_rad, beta_rad, phi_rad, theta_rad, psi_rad,
    p_radps, q_radps, r_radps, pn_ft, pe_ft, alt_ft, pow_pct``; ``alt_ft`` positive up.
    Controls, with the textbook's signs: ``throttle`` (0-1, 1 = maximum afterburner; not
    clipped), ``elevator_deg`` (positive trailing edge down: nose-down moment),
    ``aileron_deg`` (positive right aileron trailing edge down: left, negative, rolling
    moment), ``rudder_deg`` (positive trailing edge left: nose-left, negative, yawing moment).

    Outputs: the standard channels. ``nz_g`` is the normal load factor at the CG, minus the
    body-z aerodynamic specific force over g: positive when the lift pushes the aircraft up
    along its -z axis, cos(theta) ~ 1 in level flight. ``ny_g`` is the body-y specific force
    over g, positive to the right. ``nz_sensor_g`` and ``ny_sensor_g`` are the same at
    ``sensor_station_ft`` ahead of the CG: ``az - xa qdot`` and ``ay + xa rdot``, the
    textbook's (and AeroBench's) correction; the centripetal terms ``xa p r`` and
    ``xa p q`` are neglected, as there. Thrust acts along body x and adds nothing to them.
    ``g`` is the model's 32.17 ft/s².

    Beyond ``AircraftModel`` it has the abilities of its bases (``aircraft.model``): its own
    gravity, surface limits and data ranges, another CG or weight, the engine's equilibrium
    and the tables' breakpoints. Trim and linearization are overplot's own.
    """

    kernel_controls: ClassVar[tuple[str, ...]] = CONTROL_NAMES  # what the kernel reads, in order
    xcg: float = 0.35
    weight_lb: float | None = None
    sensor_station_ft: float = 15.0
    mass_model: MassModel = "textbook_rounded"
    transonic: TransonicLaw = NO_SHIFT
    _inv_mass: float = field(init=False, repr=False)
    _scalars: FloatArray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.mass_model not in ("textbook_rounded", "textbook_exact"):
            raise AircraftError(
                f"mass_model must be 'textbook_rounded' or 'textbook_exact', got "
                f"{self.mass_model!r}"
            )
        if self.weight_lb is not None:
            if not (math.isfinite(self.weight_lb) and self.weight_lb > 0):
                raise AircraftError(f"weight_lb must be a positive weight, got {self.weight_lb}")
            object.__setattr__(self, "mass_model", "textbook_exact")
        if not math.isfinite(self.xcg):
            raise AircraftError(f"xcg must be a finite fraction of the chord, got {self.xcg}")
        if self.mass_model == "textbook_rounded":
            inv_mass = float(_ROUNDED["rm_1_per_slug"])
        else:
            weight = float(_EXACT["WEIGHT_lb"]) if self.weight_lb is None else self.weight_lb
            inv_mass = float(_EXACT["GD_ft_s2"]) / weight
        object.__setattr__(self, "_inv_mass", inv_mass)
        scalars = _AIRCRAFT_SCALARS.copy()
        scalars[kernel.XCG] = self.xcg
        scalars[kernel.INV_MASS_PER_SLUG] = inv_mass
        scalars[kernel.EXACT_MASS] = float(self.mass_model == "textbook_exact")
        scalars[kernel.SENSOR_STATION_FT] = self.sensor_station_ft
        law = self.transonic
        scalars[kernel.TRANSONIC_ONSET_MACH : kernel.CL_CANARD_PER_DEG] = (
            law.onset_mach, law.per_mach, law.dx_ac_at_full, law.dcmq_at_full
        )  # fmt: skip
        scalars[kernel.CL_CANARD_PER_DEG : kernel.C1_TO_HE] = self.added_effectiveness
        scalars.setflags(write=False)
        object.__setattr__(self, "_scalars", scalars)

    @property
    def added_effectiveness(self) -> tuple[float, float, float, float]:
        """CL and Cm per degree of an added canard, then of an added strake flap (controls 5
        and 6, in the kernel's order); the F-16 has neither."""
        return (0.0, 0.0, 0.0, 0.0)

    # -- the AircraftModel interface ---------------------------------------------------
    @property
    def name(self) -> str:
        return "f16"

    @property
    def state_names(self) -> tuple[str, ...]:
        return STATE_NAMES

    @property
    def control_names(self) -> tuple[str, ...]:
        return CONTROL_NAMES

    @property
    def output_names(self) -> tuple[str, ...]:
        return OUTPUT_NAMES

    @property
    def gravity_fps2(self) -> float:
        """The model's gravity, 32.17 ft/s² (the textbook's GD)."""
        return _G

    @property
    def mass_slug(self) -> float:
        """The mass the force equations use, slug."""
        return 1.0 / self._inv_mass

    @property
    def limits(self) -> Mapping[str, SurfaceLimits]:
        """Control position limits (AeroBench ``CtrlLimits``) and actuator rate limits
        (60, 80, 120 deg/s: Stevens, Lewis & Johnson Appendix A.4, via archimedes)."""
        return SURFACE_LIMITS

    @property
    def valid_ranges(self) -> Mapping[str, tuple[float, float]]:
        """Where the data are data (outside, the tables extrapolate): ``alpha_deg``,
        ``beta_deg``, surfaces, ``pow_pct``, ``alt_ft``, ``mach`` (F16SimStevens comments,
        ``model_constants.json`` ``valid_ranges``)."""
        return _VALID_RANGES

    def with_configuration(
        self, *, xcg: float | None = None, weight_lb: float | None = None
    ) -> F16:
        """The same aircraft at another CG or weight (None keeps the current one)."""
        return replace(
            self,
            xcg=self.xcg if xcg is None else xcg,
            weight_lb=self.weight_lb if weight_lb is None else weight_lb,
        )

    def derivatives(self, x: FloatArray, u: FloatArray) -> FloatArray:
        """The state derivative, per second in each state's unit, in ``state_names`` order.

        The textbook's subroutine F (Stevens, Lewis & Johnson 2015, Section 3.5 and
        Appendix A): tables and build-up, flat-Earth body-axis force equations recast in
        (vt, alpha, beta), Euler-angle kinematics, moment equations and navigation.
        """
        return kernel.derivatives(*_checked(x, u, self.kernel_controls), self._scalars, *_TABLES)

    def outputs(self, x: FloatArray, u: FloatArray) -> FloatArray:
        """The output channels, in ``output_names`` order (see the class notes)."""
        return kernel.outputs(*_checked(x, u, self.kernel_controls), self._scalars, *_TABLES)

    def breakpoints(self, x: FloatArray, u: FloatArray) -> dict[str, tuple[float, ...]]:
        """Values of each state and control where the model is not smooth near ``(x, u)``.

        The tables are piecewise linear with kinks at their interior breakpoints (not at the
        edges, which they extrapolate); the engine switches branches at 50 % power and at
        throttle 0.77 and 50/64.94; the ADC's temperature stops at 35,000 ft; thrust has
        kinks at Mach and altitude breakpoints, which vt and alt reach at values that
        depend on the other. Linearization uses these to keep its differences in one cell.
        """
        vals = np.asarray(x, dtype=np.float64).tolist()
        vt, alt = vals[0], vals[11]
        rtod = _RTOD
        abs_beta = _T.abs_beta.interior
        beta = sorted({*abs_beta, *(-b for b in abs_beta), *_T.beta.interior})
        sound = adc_speed_of_sound_fps(alt)
        alt_kinks = [*_T.altitude.interior, ADC_TEMPERATURE_CAP_ALT_FT]
        alt_kinks += [adc_alt_ft_at_mach(vt, m) for m in _T.mach.interior]
        cpow = tgear(float(np.asarray(u, dtype=np.float64)[0]))
        return {
            "vt_fps": tuple(m * sound for m in _T.mach.interior),
            "alpha_rad": tuple(a / rtod for a in _T.alpha.interior),
            "beta_rad": tuple(b / rtod for b in beta),
            "alt_ft": tuple(sorted(alt_kinks)),
            "pow_pct": (cpow - 50.0, cpow - 25.0, 50.0),
            "throttle": (50.0 / 64.94, 0.77),
            "elevator_deg": _T.elevator.interior,
        }

    def equilibrium_states(self, controls: Mapping[str, float]) -> dict[str, float]:
        """The engine state in equilibrium with the controls: ``pow_pct = tgear(throttle)``
        (then ``power_rate`` is zero on either branch). Trim uses this."""
        return {"pow_pct": tgear(controls["throttle"])}


def _checked(
    x: FloatArray, u: FloatArray, controls: tuple[str, ...]
) -> tuple[FloatArray, FloatArray]:
    # The kernel reads 13 and 4 (or 6) contiguous floats and checks nothing.
    xs = np.ascontiguousarray(x, dtype=np.float64)
    us = np.ascontiguousarray(u, dtype=np.float64)
    if xs.shape != (13,) or us.shape != (len(controls),):
        raise ValueError(
            f"the model takes 13 states {STATE_NAMES} and {len(controls)} controls "
            f"{controls}; got {xs.size} and {us.size}"
        )
    return xs, us


def _limits() -> Mapping[str, SurfaceLimits]:
    position = _C["control_limits_aerobench"]
    rates = _C["actuators_archimedes_full_config"]["rate_limits_deg_s"]

    def limit(name: str, rate_key: str | None) -> SurfaceLimits:
        low, high = position[name]
        rate = None if rate_key is None else float(rates[rate_key])
        return SurfaceLimits(min=float(low), max=float(high), rate_dps=rate)

    return MappingProxyType(
        {
            "throttle": limit("throttle", None),
            "elevator_deg": limit("elevator_deg", "elevator"),
            "aileron_deg": limit("aileron_deg", "aileron"),
            "rudder_deg": limit("rudder_deg", "rudder"),
        }
    )


# The F-16's control limits, for every model and flight-control system that flies its surfaces.
SURFACE_LIMITS = _limits()
_VALID_RANGES: Mapping[str, tuple[float, float]] = MappingProxyType(
    {
        name.replace("_percent", "_pct"): (float(bounds[0]), float(bounds[1]))
        for name, bounds in _C["valid_ranges"].items()
        if name != "source"
    }
)
