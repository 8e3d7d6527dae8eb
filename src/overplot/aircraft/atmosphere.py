"""Two atmospheres, kept apart on purpose.

``adc`` is the F-16 model's own air-data computer (Stevens, Lewis & Johnson, *Aircraft Control
and Simulation*, 3rd ed., 2015, subroutine ADC; 2nd ed. pp. 63-65): a linear temperature lapse
with an isothermal cap above 35,000 ft and density by a power law. It is part of the model,
and its check case (Table 3.5-2) is reproduced only with exactly these formulas.

``standard_atmosphere`` is the 1976 U.S. Standard Atmosphere (NOAA/NASA/USAF, NOAA-S/T 76-1562,
1976), troposphere and lower stratosphere, used to turn a test point's Mach number into true
airspeed. The two differ slightly (the ADC's sea level is 519 R and 0.002377 slug/ft³ against
518.67 R and 0.0023769 slug/ft³), which is why a trim at Mach 0.45 reports the model's own
``mach`` output a little off 0.45.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from importlib import resources

import numpy as np

from overplot.aircraft import f16_kernel
from overplot.errors import AircraftError
from overplot.units import UNITS

# -- the model's air-data computer ---------------------------------------------------------

_ADC_TFAC_PER_FT = 0.703e-5  # tfac = 1 - 0.703e-5 h   (ADC, model_constants.json)
_ADC_T0_DEGR = 519.0  # sea-level temperature, Rankine
_ADC_T_CAP_DEGR = 390.0  # temperature from 35,000 ft up
_ADC_CAP_ALT_FT = 35000.0
_ADC_DENSITY_EXPONENT = 4.14
_ADC_GAMMA_R = 1.4 * 1716.3  # gamma * R of air, ft²/(s² R)


def _read_adc_rho0_slugpft3() -> float:
    text = (
        resources.files("overplot.aircraft").joinpath("data/f16_model_constants.json").read_text()
    )
    return float(json.loads(text)["atmosphere_adc"]["rho0_slug_ft3"])


_ADC_RHO0_SLUGPFT3 = _read_adc_rho0_slugpft3()  # 0.002377, read once at import

_ADC_BY_NAME = {
    "tfac_per_ft": _ADC_TFAC_PER_FT,
    "t0_degr": _ADC_T0_DEGR,
    "t_cap_degr": _ADC_T_CAP_DEGR,
    "cap_alt_ft": _ADC_CAP_ALT_FT,
    "density_exponent": _ADC_DENSITY_EXPONENT,
    "gamma_r": _ADC_GAMMA_R,
    "rho0_slugpft3": _ADC_RHO0_SLUGPFT3,
}
ADC_CONSTANTS = np.array([_ADC_BY_NAME[name] for name in f16_kernel.ADC_NAMES])
"""The ADC's constants in the compiled model's order (``f16_kernel.ADC_NAMES``)."""
ADC_CONSTANTS.setflags(write=False)


@dataclass(frozen=True)
class AirData:
    """What the model's air-data computer gives at one true airspeed and altitude."""

    mach: float
    qbar_psf: float
    temperature_degr: float
    density_slugpft3: float


def adc(vt_fps: float, alt_ft: float) -> AirData:
    """The F-16 model's air-data computer (the textbook's subroutine ``ADC``).

    Parameters
    ----------
    vt_fps
        True airspeed, ft/s.
    alt_ft
        Altitude, ft.

    Returns
    -------
    AirData
        Mach number, dynamic pressure (lbf/ft²), temperature (Rankine) and density
        (slug/ft³), by ``tfac = 1 - 0.703e-5 h``, ``T = 519 tfac`` (390 R from 35,000 ft),
        ``rho = 0.002377 tfac**4.14``, ``mach = vt / sqrt(1.4 * 1716.3 * T)``,
        ``qbar = rho vt² / 2``. Density keeps the power law above 35,000 ft, as the
        textbook's code does.

    References
    ----------
    Stevens, Lewis & Johnson (2015), Appendix A (ADC); the formulas are those of
    ``model_constants.json`` ``atmosphere_adc``.
    """
    tfac = 1.0 - _ADC_TFAC_PER_FT * alt_ft
    temperature = _ADC_T_CAP_DEGR if alt_ft >= _ADC_CAP_ALT_FT else _ADC_T0_DEGR * tfac
    rho = _ADC_RHO0_SLUGPFT3 * tfac**_ADC_DENSITY_EXPONENT
    mach = vt_fps / math.sqrt(_ADC_GAMMA_R * temperature)
    return AirData(mach, 0.5 * rho * vt_fps * vt_fps, temperature, rho)


def adc_mach_qbar(vt_fps: float, alt_ft: float) -> tuple[float, float]:
    """Mach number and dynamic pressure (lbf/ft²) of ``adc``, without building a record.

    It is the compiled function that the model's derivative calls in its real-time loop
    (``f16_kernel.adc_mach_qbar``); see ``adc`` for the formulas.
    """
    return f16_kernel.adc_mach_qbar(vt_fps, alt_ft, ADC_CONSTANTS)


def adc_speed_of_sound_fps(alt_ft: float) -> float:
    """The speed of sound (ft/s) that ``adc`` divides by at ``alt_ft``."""
    tfac = 1.0 - _ADC_TFAC_PER_FT * alt_ft
    temperature = _ADC_T_CAP_DEGR if alt_ft >= _ADC_CAP_ALT_FT else _ADC_T0_DEGR * tfac
    return math.sqrt(_ADC_GAMMA_R * temperature)


def adc_alt_ft_at_mach(vt_fps: float, mach: float) -> float:
    """The altitude (ft) at which ``adc`` gives Mach ``mach`` at ``vt_fps``, by its linear
    temperature lapse (the answer is meaningful below 35,000 ft only)."""
    temperature = (vt_fps / mach) ** 2 / _ADC_GAMMA_R
    return (1.0 - temperature / _ADC_T0_DEGR) / _ADC_TFAC_PER_FT


ADC_TEMPERATURE_CAP_ALT_FT = _ADC_CAP_ALT_FT
"""The altitude (ft) where the ADC's temperature stops falling: a kink of the model."""

# -- the 1976 U.S. Standard Atmosphere ------------------------------------------------------

_G0_MPS2 = 9.80665  # standard gravity
_R_STAR = 8.31432  # universal gas constant as the 1976 standard states it, J/(mol K)
_M0_KGPMOL = 28.9644e-3  # sea-level molar mass of air
_R_AIR = _R_STAR / _M0_KGPMOL  # 287.0531 J/(kg K)
_GAMMA = 1.4
_T0_K = 288.15
_P0_PA = 101325.0
_LAPSE_KPM = -0.0065  # troposphere, K per geopotential metre
_H_TROPOPAUSE_M = 11000.0
_T_TROPOPAUSE_K = 216.65
_H_TOP_M = 20000.0  # top of the isothermal layer, where the next lapse rate begins
_H_BOTTOM_M = -5000.0  # the standard's tables start here

_FT_M = UNITS["ft"].si_factor
_PSF_PA = UNITS["psf"].si_factor
_SLUG_KG = UNITS["lb"].si_factor / _FT_M  # 1 slug = 1 lbf s²/ft
_SLUGPFT3_KGPM3 = _SLUG_KG / _FT_M**3
_DEGR_K = 5.0 / 9.0

TROPOPAUSE_ALT_FT = _H_TROPOPAUSE_M / _FT_M
"""The tropopause, 11,000 geopotential metres = 36,089.24 ft."""

STANDARD_ATMOSPHERE_RANGE_FT = (_H_BOTTOM_M / _FT_M, _H_TOP_M / _FT_M)
"""The geopotential altitudes (ft) this module covers: -16,404 ft to 65,617 ft."""


@dataclass(frozen=True)
class AtmosphereState:
    """The 1976 U.S. Standard Atmosphere at one geopotential altitude, in English units."""

    alt_ft: float
    temperature_degr: float
    pressure_psf: float
    density_slugpft3: float
    speed_of_sound_fps: float


def standard_atmosphere(alt_ft: float) -> AtmosphereState:
    """The 1976 U.S. Standard Atmosphere from -5 km to 20 km geopotential altitude.

    Parameters
    ----------
    alt_ft
        Geopotential altitude, ft. On a standard day it is the pressure altitude that
        test points are flown at; it differs from geometric altitude by under 0.2 %
        in this range (``H = r0 Z / (r0 + Z)``, ``r0`` = 6,356,766 m).

    Returns
    -------
    AtmosphereState
        Temperature (Rankine), pressure (lbf/ft²), density (slug/ft³) and speed of sound
        (ft/s). Troposphere: ``T = 288.15 K - 6.5 K/km H``,
        ``p = p0 (T/T0)**(g0 M0 / (R* 6.5 K/km))``; above 11 km the isothermal layer at
        216.65 K with ``p = p11 exp(-g0 M0 (H - 11 km) / (R* T))``; ``rho = p M0/(R* T)``,
        ``a = sqrt(1.4 R* T / M0)``.

    Raises
    ------
    ValueError
        Outside -16,404 ft .. 65,617 ft, where other layers of the standard apply.

    References
    ----------
    U.S. Standard Atmosphere, 1976 (NOAA-S/T 76-1562), eqs. 23, 33a-b, 42 and 50, with
    ``R* = 8.31432 J/(mol K)``, ``M0 = 28.9644 kg/kmol``, ``g0 = 9.80665 m/s²``.
    """
    h_m = alt_ft * _FT_M
    low, high = STANDARD_ATMOSPHERE_RANGE_FT
    if not (_H_BOTTOM_M <= h_m <= _H_TOP_M):
        raise AircraftError(
            f"alt_ft = {alt_ft} is outside the standard atmosphere's troposphere and lower "
            f"stratosphere ({low:.0f} ft to {high:.0f} ft)"
        )
    exponent = _G0_MPS2 / (_R_AIR * -_LAPSE_KPM)
    if h_m <= _H_TROPOPAUSE_M:
        temperature_k = _T0_K + _LAPSE_KPM * h_m
        pressure_pa = _P0_PA * (temperature_k / _T0_K) ** exponent
    else:
        temperature_k = _T_TROPOPAUSE_K
        p11 = _P0_PA * (_T_TROPOPAUSE_K / _T0_K) ** exponent
        pressure_pa = p11 * math.exp(-_G0_MPS2 * (h_m - _H_TROPOPAUSE_M) / (_R_AIR * temperature_k))
    density = pressure_pa / (_R_AIR * temperature_k)
    speed_of_sound = math.sqrt(_GAMMA * _R_AIR * temperature_k)
    return AtmosphereState(
        alt_ft=alt_ft,
        temperature_degr=temperature_k / _DEGR_K,
        pressure_psf=pressure_pa / _PSF_PA,
        density_slugpft3=density / _SLUGPFT3_KGPM3,
        speed_of_sound_fps=speed_of_sound / _FT_M,
    )


def mach_to_vt_fps(mach: float, alt_ft: float) -> float:
    """True airspeed (ft/s) of Mach ``mach`` at geopotential ``alt_ft`` on a standard day."""
    return mach * standard_atmosphere(alt_ft).speed_of_sound_fps


def vt_fps_to_mach(vt_fps: float, alt_ft: float) -> float:
    """Mach number of true airspeed ``vt_fps`` at geopotential ``alt_ft`` on a standard day."""
    return vt_fps / standard_atmosphere(alt_ft).speed_of_sound_fps
