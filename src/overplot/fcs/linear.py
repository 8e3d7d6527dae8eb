"""The linear realization: the airframe augmented with the flight-control system.

As the paper's Fig. 1: the continuous part (airframe, actuator, sensors, anti-aliasing
filters) is discretized by zero-order hold as one block at the computer's frame, then joined
with the discrete law, notch and computation delay; the actuator command's transport delay is
realized exactly. The model is driven by the pilot's stick (through the deadband, which the
caller applies) and reports the airframe's channels and the elevator's position and rate.
"""

from __future__ import annotations

from collections.abc import Sequence

from overplot.fcs.description import FlightControlSystem
from overplot.fcs.laws import PITCH_SENSED, actuator_block, pitch_law_blocks, sensor_blocks
from overplot.lti.assemble import assemble
from overplot.lti.statespace import StateSpace

STICK_DRIVEN_OUTPUTS = ("alpha_deg", "q_dps", "theta_deg", "nz_g", "elevator_deg",
                        "elevator_rate_dps")  # fmt: skip


def augmented_pitch_model(
    airframe: StateSpace,
    fcs: FlightControlSystem,
    *,
    outputs: Sequence[str] = STICK_DRIVEN_OUTPUTS,
) -> StateSpace:
    """The stick-driven longitudinal model at the computer's frame ``fcs.dt_s``.

    ``airframe`` is the continuous longitudinal linearization with input ``elevator_deg`` and
    at least the outputs ``q_dps``, ``alpha_deg``, ``nz_g`` (and any others asked for).
    """
    sensors = [b for channel in PITCH_SENSED for b in sensor_blocks(channel, fcs.sensors[channel])]
    actuator = actuator_block("elevator_deg", fcs.actuators["elevator_deg"])
    used = set(outputs) | set(PITCH_SENSED)
    # Outputs that feed nothing and are not asked for: the airframe's extra channels, and the
    # actuator's rate when only positions are wanted.
    unused = [o for o in (*airframe.outputs, *actuator.outputs) if o not in used]
    return assemble(
        [airframe, actuator, *sensors, *pitch_law_blocks(fcs)],
        dt_s=fcs.dt_s,
        inputs=["stick_pitch_in"],
        outputs=list(outputs),
        discard=unused,
        input_delays_s={"elevator_cmd_deg": fcs.command_delay_s} if fcs.command_delay_s else None,
    )
