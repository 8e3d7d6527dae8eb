"""The flight-control system as named blocks: the one place where the description becomes
dynamics. The linear model builder assembles these blocks with the airframe; the flight
computer and the simulator's hardware models step the very same blocks.

Signal names (all perturbation-free, in engineering units):
- sensors: ``q_dps`` -> ``q_sensed_dps`` -> anti-aliasing -> ``q_filtered_dps``
  (likewise ``alpha_deg``, ``nz_g``, ``p_dps``, ``r_dps``);
- pitch law: ``stick_pitch_in`` (after the deadband) -> ``q_cmd_dps``; ``q_filtered_dps`` ->
  notches -> ``q_notched_dps`` (``nz_notched_g`` likewise where nz has notches); -> per
  effector of the gang ``elevator_law_deg`` -> computation delay -> ``elevator_cmd_deg``;
- actuator: ``elevator_cmd_deg`` -> ``elevator_deg``, ``elevator_rate_dps``.
"""

from __future__ import annotations

from overplot.fcs.description import Actuator, FlightControlSystem, Sensor
from overplot.lti import blocks
from overplot.lti.assemble import connect
from overplot.lti.discretize import zoh
from overplot.lti.statespace import StateSpace

PITCH_SENSED = ("q_dps", "alpha_deg", "nz_g")
LATERAL_SENSED = ("p_dps", "r_dps")


def filtered(channel: str) -> str:
    """The name of a sensor's output after its anti-aliasing filter: q_dps -> q_filtered_dps."""
    stem, _, unit = channel.rpartition("_")
    return f"{stem}_filtered_{unit}"


def sensor_blocks(channel: str, sensor: Sensor) -> list[StateSpace]:
    """Continuous: the sensor's own dynamics, then its anti-aliasing filter."""
    stem, _, unit = channel.rpartition("_")
    sensed = f"{stem}_sensed_{unit}"
    chain = []
    if sensor.tau_s > 0:
        chain.append(blocks.first_order_lag(f"{stem}_sensor", input=channel, output=sensed,
                                            tau_s=sensor.tau_s))  # fmt: skip
    else:
        chain.append(blocks.gain(f"{stem}_sensor", input=channel, output=sensed, k=1.0))
    chain.append(
        blocks.antialias(
            f"{stem}_antialias", input=sensed, output=filtered(channel),
            order=sensor.antialias_order, cutoff_hz=sensor.antialias_cutoff_hz,
            kind=sensor.antialias_kind,  # type: ignore[arg-type]
        )
    )  # fmt: skip
    return chain


def actuator_block(surface: str, actuator: Actuator) -> StateSpace:
    """Continuous, linear part of an actuator (the limits live in ``fcs.hardware``)."""
    stem = surface.removesuffix("_deg")
    return blocks.second_order_actuator(
        f"{stem}_actuator", input=command(surface), output=surface,
        rate_output=surface_rate(surface), wn_radps=actuator.wn_radps, zeta=actuator.zeta,
    )  # fmt: skip


def surface_rate(surface: str) -> str:
    """A surface's rate channel: elevator_deg -> elevator_rate_dps."""
    return f"{surface.removesuffix('_deg')}_rate_dps"


def notched(channel: str, fcs: FlightControlSystem) -> str:
    """The signal the pitch law reads of a sensed channel: after its notches, if it has any."""
    if not fcs.pitch.notches.get(channel):
        return filtered(channel)
    stem, _, unit = channel.rpartition("_")
    return f"{stem}_notched_{unit}"


def _notch_blocks(fcs: FlightControlSystem) -> list[StateSpace]:
    """Each channel's notches in cascade: ``q_notch``, ``q_notch2``, ... to ``q_notched_dps``."""
    chain = []
    for channel, notches in fcs.pitch.notches.items():
        stem, _, unit = channel.rpartition("_")
        signal = filtered(channel)
        for i, n in enumerate(notches, start=1):
            name = f"{stem}_notch{i if i > 1 else ''}"
            out = notched(channel, fcs) if i == len(notches) else f"{stem}_notch{i}_{unit}"
            chain.append(blocks.notch_discrete(name, input=signal, output=out,
                                               center_hz=n.center_hz, depth_db=n.depth_db,
                                               width_hz=n.width_hz, dt_s=fcs.dt_s))  # fmt: skip
            signal = out
    return chain


def pitch_law_blocks(fcs: FlightControlSystem) -> list[StateSpace]:
    """Discrete blocks of the pitch law, from the deadbanded stick and the filtered sensors
    to each effector's command (``elevator_cmd_deg``; each its gang's share of the law)."""
    law, dt = fcs.pitch, fcs.dt_s
    ganged = []
    for effector in law.effectors:
        stem, k = effector.surface.removesuffix("_deg"), effector.gain
        ganged += [
            blocks.summing_junction(
                f"{stem}_law",
                inputs={"q_pi_deg": -k, notched("alpha_deg", fcs): k * law.k_alpha_deg_per_deg,
                        notched("nz_g", fcs): k * law.k_nz_deg_per_g},
                output=f"{stem}_law_deg",
                dt_s=dt,
            ),
            blocks.unit_delay(f"{stem}_computation", input=f"{stem}_law_deg",
                              output=f"{stem}_cmd_deg", dt_s=dt, frames=fcs.computation_frames),
        ]  # fmt: skip
    return [
        _discrete_prefilter(fcs),
        *_notch_blocks(fcs),
        blocks.summing_junction("q_error", inputs={"q_cmd_dps": 1.0,
                                                   notched("q_dps", fcs): -1.0},
                                output="q_error_dps", dt_s=dt),
        blocks.pi_controller("q_pi", input="q_error_dps", output="q_pi_deg", dt_s=dt,
                             kp=law.kp_deg_per_dps, ki=law.ki_deg_per_deg),
        *ganged,
    ]  # fmt: skip


def _discrete_prefilter(fcs: FlightControlSystem) -> StateSpace:
    """Stick shaping: gain to a pitch-rate command, through a first-order lag discretized by
    zero-order hold at the computer's frame (the stick is sampled and held)."""
    law = fcs.pitch
    lag = blocks.first_order_lag(
        "stick_prefilter", input="stick_pitch_in", output="q_cmd_dps",
        tau_s=law.prefilter_tau_s, k=law.stick_gain_dps_per_in,
    )  # fmt: skip
    return zoh(lag, fcs.dt_s)


PITCH_LAW_INPUTS = ("stick_pitch_in", *(filtered(c) for c in PITCH_SENSED))


def command(surface: str) -> str:
    """The flight computer's command to a surface's actuator: elevator_deg -> elevator_cmd_deg."""
    return f"{surface.removesuffix('_deg')}_cmd_deg"


def pitch_law(fcs: FlightControlSystem) -> StateSpace:
    """The whole discrete pitch law as one system (what the flight computer steps), with one
    output per effector, in the gang's order."""
    outputs = [command(s) for s in fcs.pitch_surfaces]
    return connect(pitch_law_blocks(fcs), inputs=PITCH_LAW_INPUTS, outputs=outputs)


def lateral_law(fcs: FlightControlSystem) -> StateSpace:
    """The discrete lateral-directional law: roll-rate command and washed-out yaw damper."""
    law, dt = fcs.lateral, fcs.dt_s

    washout = zoh(blocks.washout("yaw_washout", input=filtered("r_dps"), output="r_washed_dps",
                                 tau_s=law.washout_tau_s), dt)  # fmt: skip
    parts = [
        blocks.summing_junction(
            "aileron_law",
            inputs={"stick_roll_in": -law.kp_roll_deg_per_dps * law.stick_gain_dps_per_in,
                    filtered("p_dps"): law.kp_roll_deg_per_dps},
            output="aileron_law_deg",
            dt_s=dt,
        ),
        washout,
        blocks.summing_junction(
            "rudder_law",
            inputs={"r_washed_dps": law.k_yaw_deg_per_dps, "pedal_in": law.pedal_gain_deg_per_in},
            output="rudder_law_deg",
            dt_s=dt,
        ),
        blocks.unit_delay("aileron_computation", input="aileron_law_deg",
                          output="aileron_cmd_deg", dt_s=dt, frames=fcs.computation_frames),
        blocks.unit_delay("rudder_computation", input="rudder_law_deg",
                          output="rudder_cmd_deg", dt_s=dt, frames=fcs.computation_frames),
    ]  # fmt: skip
    return connect(
        parts,
        inputs=["stick_roll_in", "pedal_in", filtered("p_dps"), filtered("r_dps")],
        outputs=["aileron_cmd_deg", "rudder_cmd_deg"],
    )


def sensor_suite(fcs: FlightControlSystem, channels: tuple[str, ...]) -> StateSpace:
    """The continuous sensors of some channels joined into one system (the simulator
    integrates it with the airframe): inputs the true channels, outputs the filtered ones."""
    chain = [b for c in channels for b in sensor_blocks(c, fcs.sensors[c])]
    return connect(chain, inputs=list(channels), outputs=[filtered(c) for c in channels])
