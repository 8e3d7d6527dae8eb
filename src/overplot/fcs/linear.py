"""The linear realization: the airframe augmented with the flight-control system.

As the paper's Fig. 1: the continuous part (airframe, actuators, sensors, anti-aliasing
filters) is discretized by zero-order hold as one block at the computer's frame, then joined
with the discrete law, notches and computation delay; each actuator command's transport delay
is realized exactly. The model is driven by the pilot's stick (through the deadband, which the
caller applies) and reports the airframe's channels and each pitch effector's position and
rate (the demo's one elevator; the x29like's canard, flaperon and strake flap).
"""

from __future__ import annotations

from collections.abc import Sequence

from overplot.fcs.description import FlightControlSystem
from overplot.fcs.laws import (
    PITCH_SENSED,
    actuator_block,
    command,
    pitch_law_blocks,
    sensor_blocks,
    surface_rate,
)
from overplot.lti.assemble import assemble
from overplot.lti.statespace import StateSpace

AIRFRAME_OUTPUTS = ("alpha_deg", "q_dps", "theta_deg", "nz_g")
STICK_DRIVEN_OUTPUTS = (*AIRFRAME_OUTPUTS, "elevator_deg", "elevator_rate_dps")
"""The outputs of a one-elevator system's stick-driven model (the demo's)."""


def stick_driven_outputs(fcs: FlightControlSystem) -> tuple[str, ...]:
    """The airframe's channels, then each pitch effector's position and rate."""
    return (*AIRFRAME_OUTPUTS, *(c for s in fcs.pitch_surfaces for c in (s, surface_rate(s))))


def augmented_pitch_model(
    airframe: StateSpace,
    fcs: FlightControlSystem,
    *,
    outputs: Sequence[str] | None = None,
) -> StateSpace:
    """The stick-driven longitudinal model at the computer's frame ``fcs.dt_s``.

    ``airframe`` is the continuous longitudinal linearization with the pitch effectors as its
    inputs (``elevator_deg``, or the gang's surfaces) and at least the outputs ``q_dps``,
    ``alpha_deg``, ``nz_g`` (and any others asked for); ``outputs`` defaults to
    ``stick_driven_outputs(fcs)``.
    """
    outputs = stick_driven_outputs(fcs) if outputs is None else outputs
    sensors = [b for channel in PITCH_SENSED for b in sensor_blocks(channel, fcs.sensors[channel])]
    actuators = [actuator_block(s, fcs.actuators[s]) for s in fcs.pitch_surfaces]
    used = set(outputs) | set(PITCH_SENSED)
    # Outputs that feed nothing and are not asked for: the airframe's extra channels, and the
    # actuators' rates when only positions are wanted.
    produced = [*airframe.outputs, *(o for a in actuators for o in a.outputs)]
    delays = {command(s): fcs.command_delay_s for s in fcs.pitch_surfaces}
    return assemble(
        [airframe, *actuators, *sensors, *pitch_law_blocks(fcs)],
        dt_s=fcs.dt_s,
        inputs=["stick_pitch_in"],
        outputs=list(outputs),
        discard=[o for o in produced if o not in used],
        input_delays_s=delays if fcs.command_delay_s else None,
    )


# Where an augmented model's states come from, by the name of the block that made them
# (``fcs.laws``'s names; the airframe's states carry no block name).
_SOURCES = (
    ("_actuator", "actuators (position and rate)"),
    ("_sensor", "sensor dynamics"),
    ("_antialias", "anti-aliasing filters"),
    ("stick_prefilter", "stick prefilter"),
    ("_notch", "structural notch filters"),
    ("q_pi", "pitch-rate integrator"),
    ("_computation", "computation delay (a frame)"),
    ("_cmd_deg", "transport delay of the actuator commands"),
)


def state_sources(model: StateSpace) -> str:
    """The model's order and where each of its states comes from, for a card's provenance:
    ``"43 states: airframe 4 (vt_fps, ...); actuators (position and rate) 6 (...); ..."``."""
    groups: dict[str, list[str]] = {}
    for state in model.states:
        block, dot, _ = state.partition(".")
        source = "airframe" if not dot else next((s for k, s in _SOURCES if k in block), block)
        groups.setdefault(source, []).append(state)
    parts = [f"{source} {len(names)} ({', '.join(names)})" for source, names in groups.items()]
    return f"{model.order} states: " + "; ".join(parts)
