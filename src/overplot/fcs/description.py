"""The description of a flight-control system: numbers only, no behaviour.

One description, two realizations (DESIGN.md, ``fcs/``): ``fcs.laws`` turns it into named
state-space blocks, from which ``fcs.linear`` assembles the augmented linear model and
``fcs.computer`` / ``fcs.hardware`` step the nonlinear system the simulator flies (deadband,
rate and position limits active). Both read the same fields, so they cannot drift apart.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Actuator:
    """A second-order surface actuator with position and rate limits."""

    wn_radps: float
    zeta: float
    rate_limit_dps: float
    min_deg: float
    max_deg: float


@dataclass(frozen=True)
class Sensor:
    """A flight-control sensor: first-order dynamics (``tau_s``, 0 for none) and an
    anti-aliasing filter ahead of the sampler."""

    tau_s: float
    antialias_order: int
    antialias_cutoff_hz: float
    antialias_kind: str = "butterworth"


@dataclass(frozen=True)
class Notch:
    """A structural notch filter, realized in the flight computer by Tustin with prewarp."""

    center_hz: float
    depth_db: float
    width_hz: float


@dataclass(frozen=True)
class Effector:
    """A pitch surface of the law's gang: ``gain`` degrees of it per degree of the law's
    command (negative for a surface that pitches the other way, as a canard)."""

    surface: str
    gain: float = 1.0


@dataclass(frozen=True)
class PitchLaw:
    """Pitch-rate command with proportional-integral action, angle-of-attack and normal-load
    feedback for static stability, and stick shaping (gain and command prefilter).

    pitch command (deg, nose down as a positive elevator) =
        -(kp e + ki int e) + k_alpha alpha + k_nz nz,   e = q_cmd - q_notched,
    q_cmd = stick_gain * (stick through the deadband), lagged by ``prefilter_tau_s``;
    each effector's command is its gang ``gain`` times the pitch command. ``notches`` are the
    structural notch filters of each sensed channel (in cascade, in order): the law reads
    the notched signal where a channel has any.
    """

    stick_deadband_in: float
    stick_gain_dps_per_in: float
    prefilter_tau_s: float
    kp_deg_per_dps: float
    ki_deg_per_deg: float  # per second of integrated pitch-rate error in degrees
    k_alpha_deg_per_deg: float
    k_nz_deg_per_g: float
    notches: dict[str, tuple[Notch, ...]]
    effectors: tuple[Effector, ...] = (Effector("elevator_deg"),)


@dataclass(frozen=True)
class LateralLaw:
    """Roll-rate command and a washed-out yaw damper.

    aileron command = -kp_roll (p_cmd - p),  p_cmd = stick_gain * stick_roll;
    rudder command = k_yaw * washout(r) + pedal_gain * pedal.
    """

    stick_deadband_in: float
    stick_gain_dps_per_in: float
    kp_roll_deg_per_dps: float
    k_yaw_deg_per_dps: float
    washout_tau_s: float
    pedal_gain_deg_per_in: float


@dataclass(frozen=True)
class FlightControlSystem:
    """A digital flight-control system at ``dt_s`` with its sensors and actuators.

    The flight computer holds its commands over a frame (zero-order hold) and they reach the
    actuators ``computation_frames`` frames late (the computer's own frame of delay), plus
    ``command_delay_s`` of transport delay, which need not be a whole number of frames.
    """

    name: str
    dt_s: float
    pitch: PitchLaw
    lateral: LateralLaw
    actuators: dict[str, Actuator]
    sensors: dict[str, Sensor]
    computation_frames: int = 1
    command_delay_s: float = 0.0
    notes: tuple[str, ...] = field(default=())

    @property
    def pitch_surfaces(self) -> tuple[str, ...]:
        return tuple(e.surface for e in self.pitch.effectors)

    @property
    def surfaces(self) -> tuple[str, ...]:
        """The surfaces it actuates, in its actuators' order (the simulator's)."""
        return tuple(self.actuators)
