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

from collections.abc import Mapping
from dataclasses import replace

from overplot.aircraft import x29like
from overplot.aircraft.f16 import SURFACE_LIMITS as F16_SURFACE_LIMITS
from overplot.channels import PRIMARY_SURFACES
from overplot.errors import UnknownNameError
from overplot.fcs.description import (
    Actuator,
    Effector,
    FlightControlSystem,
    LateralLaw,
    Notch,
    PitchLaw,
    Sensor,
)
from overplot.lti.card import SurfaceLimits


def _actuator(
    surface: str, limits: Mapping[str, SurfaceLimits] = F16_SURFACE_LIMITS, wn_radps: float = 40.0
) -> Actuator:
    """The actuator of ``surface``: its position and rate limits are the aircraft model's own
    (the F-16's ``aircraft.f16.SURFACE_LIMITS`` by default), the dynamics second order."""
    limit = limits[surface]
    if limit.rate_dps is None:
        raise ValueError(f"the aircraft's data give {surface} no rate limit")
    return Actuator(
        wn_radps=wn_radps,
        zeta=0.7,
        rate_limit_dps=limit.rate_dps,
        min_deg=limit.min,
        max_deg=limit.max,
    )


# The sensors' lags (both aircraft's): rate gyros 5 ms, the alpha vane 20 ms, the
# accelerometer 10 ms; the roll and yaw rates anti-aliased at second order, 10 Hz.
_GYRO_TAU_S, _ALPHA_TAU_S, _NZ_TAU_S = 0.005, 0.02, 0.01
_RATE_SENSOR = Sensor(tau_s=_GYRO_TAU_S, antialias_order=2, antialias_cutoff_hz=10.0)
# The first wing bending mode, notched on the pitch rate (the demo) or every pitch feedback.
_NOTCH_WING = Notch(center_hz=11.0, depth_db=20.0, width_hz=4.0)


def _sensors(pitch_antialias_order: int, pitch_antialias_cutoff_hz: float) -> dict[str, Sensor]:
    """The five sensors, the pitch feedbacks' (q, alpha, nz) behind anti-aliasing filters of
    this order and cutoff; what differs between the aircraft is only that filter."""

    def pitch(tau_s: float) -> Sensor:
        return Sensor(
            tau_s=tau_s,
            antialias_order=pitch_antialias_order,
            antialias_cutoff_hz=pitch_antialias_cutoff_hz,
        )

    return {
        "q_dps": pitch(_GYRO_TAU_S),
        "p_dps": _RATE_SENSOR,
        "r_dps": _RATE_SENSOR,
        "alpha_deg": pitch(_ALPHA_TAU_S),
        "nz_g": pitch(_NZ_TAU_S),
    }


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
        notches={"q_dps": (_NOTCH_WING,)},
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
    sensors=_sensors(pitch_antialias_order=2, pitch_antialias_cutoff_hz=10.0),
    computation_frames=1,
    command_delay_s=0.010,
)

# The x29like's (aircraft.x29like): the demo's law, its pitch command ganged to canard,
# flaperon and strake flap by the aircraft's schedule (PITCH_GANG, scaled to the demo
# elevator's pitch power), lower gains than the demo's for the filters' added lag (closed-loop
# damping at least 0.5 at the three test points of cards/x29like.toml), an actuator for each
# (the canard's larger surface slower: 30 rad/s and the lowest rate limit), fourth-order
# anti-aliasing filters and structural notches on every pitch feedback (the first wing
# bending mode at 11 Hz, the demo's, and a fuselage mode at 16 Hz on q and nz); the rest
# (the frame and delays, the lateral law, the sensors' lags) the demo's. All of it is
# assumed, in the X-29A's pattern, not its published numbers (the paper gives none).
_NOTCH_FUSELAGE = Notch(center_hz=16.0, depth_db=15.0, width_hz=4.0)
X29LIKE_FCS = replace(
    DEMO_FCS,
    name="x29like-fcs-1",
    pitch=replace(
        DEMO_FCS.pitch,
        kp_deg_per_dps=0.5,
        ki_deg_per_deg=0.6,
        k_alpha_deg_per_deg=0.5,
        k_nz_deg_per_g=0.5,
        notches={
            "q_dps": (_NOTCH_WING, _NOTCH_FUSELAGE),
            "alpha_deg": (_NOTCH_WING,),
            "nz_g": (_NOTCH_WING, _NOTCH_FUSELAGE),
        },
        effectors=tuple(Effector(s, x29like.PITCH_GANG[s]) for s in x29like.PITCH_EFFECTORS),
    ),
    actuators={
        "canard_deg": _actuator("canard_deg", x29like.SURFACE_LIMITS, wn_radps=30.0),
        "flap_deg": _actuator("flap_deg", x29like.SURFACE_LIMITS),
        "strake_deg": _actuator("strake_deg", x29like.SURFACE_LIMITS),
        "aileron_deg": _actuator("aileron_deg", x29like.SURFACE_LIMITS),
        "rudder_deg": _actuator("rudder_deg", x29like.SURFACE_LIMITS),
    },
    sensors=_sensors(pitch_antialias_order=4, pitch_antialias_cutoff_hz=12.0),
)

FLIGHT_CONTROL_SYSTEMS = {"demo": DEMO_FCS, "x29like": X29LIKE_FCS}


def flight_control_system(aircraft: str) -> FlightControlSystem:
    """The flight-control system of an aircraft, by the aircraft's name."""
    try:
        return FLIGHT_CONTROL_SYSTEMS[aircraft]
    except KeyError:
        raise UnknownNameError(
            f"aircraft {aircraft!r} has no flight-control system in overplot "
            f"(those that do: {sorted(FLIGHT_CONTROL_SYSTEMS)})"
        ) from None
