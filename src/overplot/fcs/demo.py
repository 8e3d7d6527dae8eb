"""The demonstration aircraft's digital flight-control system (an X-29-like pitch problem).

The demo airframe (``overplot.aircraft.demo``) is the Stevens & Lewis F-16 with its centre of
gravity at 0.45 of the mean aerodynamic chord: its bare-airframe short period is then a real
unstable root of +1.8 to +2.1 rad/s between sea level and 20,000 ft (at the reference 0.35
it is +0.1 rad/s), so, as on the X-29A, a linear model driven by measured surface positions
diverges within seconds and the prediction must include the flight-control system.

Gains were chosen on the augmented linear model (``fcs.linear``) at the demo test points for
closed-loop damping of at least 0.4 with one frame of computation delay and 10 ms of
transport delay; a sharp 3-inch stick rap then asks the elevator for about 90 deg/s, past its
60 deg/s rate limit, while doublets of an inch stay well inside it.
"""

from __future__ import annotations

from overplot.aircraft.f16 import SURFACE_LIMITS as F16_SURFACE_LIMITS
from overplot.channels import PRIMARY_SURFACES
from overplot.errors import UnknownNameError
from overplot.fcs.description import (
    Actuator,
    FlightControlSystem,
    LateralLaw,
    Notch,
    PitchLaw,
    Sensor,
)


def _actuator(surface: str) -> Actuator:
    """The F-16's actuator of ``surface``: its position and rate limits are the F-16 model's
    own (``aircraft.f16.SURFACE_LIMITS``), the dynamics second order at 40 rad/s."""
    limits = F16_SURFACE_LIMITS[surface]
    if limits.rate_dps is None:
        raise ValueError(f"the F-16 data give {surface} no rate limit")
    return Actuator(
        wn_radps=40.0,
        zeta=0.7,
        rate_limit_dps=limits.rate_dps,
        min_deg=limits.min,
        max_deg=limits.max,
    )


_RATE_SENSOR = Sensor(tau_s=0.005, antialias_order=2, antialias_cutoff_hz=10.0)

DEMO_FCS = FlightControlSystem(
    name="demo-fcs-1",
    dt_s=0.025,
    pitch=PitchLaw(
        stick_deadband_in=0.05,
        stick_gain_dps_per_in=5.0,
        prefilter_tau_s=0.06,
        kp_deg_per_dps=0.6,
        ki_deg_per_deg=1.0,
        k_alpha_deg_per_deg=0.5,
        k_nz_deg_per_g=1.0,
        notch=Notch(center_hz=11.0, depth_db=20.0, width_hz=4.0),
    ),
    lateral=LateralLaw(
        stick_deadband_in=0.05,
        stick_gain_dps_per_in=20.0,
        kp_roll_deg_per_dps=0.2,
        k_yaw_deg_per_dps=0.5,
        washout_tau_s=1.0,
        pedal_gain_deg_per_in=6.0,
    ),
    actuators={s: _actuator(s) for s in PRIMARY_SURFACES},
    sensors={
        "q_dps": _RATE_SENSOR,
        "p_dps": _RATE_SENSOR,
        "r_dps": _RATE_SENSOR,
        "alpha_deg": Sensor(tau_s=0.02, antialias_order=2, antialias_cutoff_hz=10.0),
        "nz_g": Sensor(tau_s=0.01, antialias_order=2, antialias_cutoff_hz=10.0),
    },
    computation_frames=1,
    command_delay_s=0.010,
)

FLIGHT_CONTROL_SYSTEMS = {"demo": DEMO_FCS}


def flight_control_system(aircraft: str) -> FlightControlSystem:
    """The flight-control system of an aircraft, by the aircraft's name."""
    try:
        return FLIGHT_CONTROL_SYSTEMS[aircraft]
    except KeyError:
        raise UnknownNameError(
            f"aircraft {aircraft!r} has no flight-control system in overplot "
            f"(those that do: {sorted(FLIGHT_CONTROL_SYSTEMS)})"
        ) from None
