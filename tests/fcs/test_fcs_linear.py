"""The augmented pitch model (fcs/linear.py) against its description and against an
independent sampled-data simulation of the same blocks: python-control joins them by signal
name, scipy discretizes the continuous part at a tenth of the frame, and the command's
transport delay is a queue of whole fine steps."""

import math
from dataclasses import replace

import control
import numpy as np
import pytest
import scipy.signal as sig

from overplot.fcs.demo import DEMO_FCS
from overplot.fcs.description import FlightControlSystem
from overplot.fcs.laws import (
    PITCH_SENSED,
    actuator_block,
    filtered,
    pitch_law_blocks,
    sensor_blocks,
)
from overplot.fcs.linear import STICK_DRIVEN_OUTPUTS, augmented_pitch_model
from overplot.lti.card import ModelCard
from overplot.lti.deadband import deadband
from overplot.lti.simulate import simulate
from overplot.lti.statespace import StateSpace

SUBSTEPS = 10  # fine steps a frame: 2.5 ms, so that the 10 ms command delay is 4 of them
SENSED = [filtered(c) for c in PITCH_SENSED]


def expected_order(airframe: StateSpace, fcs: FlightControlSystem) -> int:
    """States the description implies: the airframe, a second-order actuator, each sensor's
    lag (if any) and anti-aliasing filter, the prefilter lag, the second-order notch, the PI
    integrator, the computation frames and one shift state per started frame of command
    delay."""
    sensors = sum(
        (1 if fcs.sensors[c].tau_s > 0 else 0) + fcs.sensors[c].antialias_order
        for c in PITCH_SENSED
    )
    delay = math.ceil(fcs.command_delay_s / fcs.dt_s - 1e-9)
    return airframe.order + 2 + sensors + 1 + 2 + 1 + fcs.computation_frames + delay


def hybrid_response(airframe: StateSpace, fcs: FlightControlSystem, stick: np.ndarray):
    """The outputs at each frame instant of the sampled-data loop, stick (after the
    deadband) in: continuous plant, discrete law, held commands ``command_delay_s`` late."""
    continuous = [
        airframe,
        actuator_block("elevator_deg", fcs.actuators["elevator_deg"]),
        *(b for c in PITCH_SENSED for b in sensor_blocks(c, fcs.sensors[c])),
    ]
    plant = control.interconnect(
        [b.to_control() for b in continuous],
        inplist=["elevator_cmd_deg"],
        outlist=[*SENSED, *STICK_DRIVEN_OUTPUTS],
        check_unused=False,
    )
    law = control.interconnect(
        [b.to_control() for b in pitch_law_blocks(fcs)],
        inplist=["stick_pitch_in", *SENSED],
        outlist=["elevator_cmd_deg"],
        check_unused=False,
    )
    assert np.all(plant.D == 0)  # the actuator has no feedthrough: sample C x alone
    h_s = fcs.dt_s / SUBSTEPS
    Ad, Bd, Cd, _, _ = sig.cont2discrete((plant.A, plant.B, plant.C, plant.D), h_s)
    delay_steps = round(fcs.command_delay_s / h_s)
    assert delay_steps * h_s == pytest.approx(fcs.command_delay_s, abs=1e-15)
    x, x_law = np.zeros(plant.nstates), np.zeros(law.nstates)
    commands: list[float] = []
    sampled = []
    for k, s in enumerate(stick):
        y = Cd @ x
        sampled.append(y[len(SENSED) :])
        u_law = np.concatenate([[s], y[: len(SENSED)]])
        commands.append(float((law.C @ x_law + law.D @ u_law)[0]))
        x_law = law.A @ x_law + law.B @ u_law
        for j in range(SUBSTEPS):
            late = k * SUBSTEPS + j - delay_steps
            x = Ad @ x + Bd[:, 0] * (commands[late // SUBSTEPS] if late >= 0 else 0.0)
    return np.array(sampled)


def test_inputs_outputs_rate_and_states_are_those_of_the_description(
    pitch_airframe: StateSpace,
) -> None:
    model = augmented_pitch_model(pitch_airframe, DEMO_FCS)
    assert model.inputs == ("stick_pitch_in",)
    assert model.outputs == STICK_DRIVEN_OUTPUTS
    assert model.dt_s == DEMO_FCS.dt_s
    assert model.order == expected_order(pitch_airframe, DEMO_FCS)
    assert set(pitch_airframe.states) <= set(model.states)
    assert len(set(model.states)) == model.order  # every state named once
    for stem in ("elevator_actuator", "q_sensor", "q_antialias", "alpha_antialias",
                 "nz_antialias", "stick_prefilter", "q_notch", "q_pi", "elevator_computation",
                 "elevator_cmd_deg.delay"):  # fmt: skip
        assert any(s.startswith(stem) for s in model.states), stem


@pytest.mark.parametrize(
    ("computation_frames", "command_delay_s"), [(1, 0.0), (2, 0.010), (1, 0.030)]
)
def test_the_state_count_follows_the_delays(
    pitch_airframe: StateSpace, computation_frames: int, command_delay_s: float
) -> None:
    fcs = replace(DEMO_FCS, computation_frames=computation_frames, command_delay_s=command_delay_s)
    assert augmented_pitch_model(pitch_airframe, fcs).order == expected_order(pitch_airframe, fcs)


@pytest.mark.parametrize("command_delay_s", [0.0, 0.010, 0.025, 0.035])
def test_step_response_is_the_sampled_data_loop_of_the_same_blocks(
    pitch_airframe: StateSpace, command_delay_s: float
) -> None:
    fcs = replace(DEMO_FCS, command_delay_s=command_delay_s)
    stick = np.zeros(120)
    stick[4:] = 1.0
    model = augmented_pitch_model(pitch_airframe, fcs)
    got = simulate(model, stick).outputs
    expected = hybrid_response(pitch_airframe, fcs, stick)
    scale = np.max(np.abs(expected), axis=0)
    assert np.all(scale > 0.1)  # every output moved
    np.testing.assert_allclose(got / scale, expected / scale, rtol=0, atol=1e-9)


def test_through_the_deadband_it_is_the_loop_with_the_stick_deadbanded_by_hand(
    pitch_airframe: StateSpace,
) -> None:
    half_width = DEMO_FCS.pitch.stick_deadband_in
    t_s = np.arange(160) * DEMO_FCS.dt_s
    stick = 0.3 * np.sin(2 * np.pi * 0.5 * t_s)  # in and out of the deadband, both ways
    model = augmented_pitch_model(pitch_airframe, DEMO_FCS)
    got = simulate(model, stick, deadbands={"stick_pitch_in": half_width}).outputs
    by_hand = np.sign(stick) * np.maximum(np.abs(stick) - half_width, 0.0)
    np.testing.assert_allclose(deadband(stick, half_width), by_hand, atol=1e-15)
    expected = hybrid_response(pitch_airframe, DEMO_FCS, by_hand)
    np.testing.assert_allclose(got, expected, atol=1e-9 * np.max(np.abs(expected)))
    # A stick held inside the deadband moves nothing.
    inside = simulate(
        model, np.full(80, 0.9 * half_width), deadbands={"stick_pitch_in": half_width}
    )
    assert np.all(inside.outputs == 0.0)


def test_other_outputs_are_rows_of_the_same_system(pitch_airframe: StateSpace) -> None:
    full = augmented_pitch_model(
        pitch_airframe, DEMO_FCS, outputs=(*STICK_DRIVEN_OUTPUTS, "vt_fps")
    )
    # With and without the actuator's rate: an unused rate output is discarded, not an error.
    for names in (("vt_fps", "q_dps", "elevator_rate_dps"), ("q_dps", "elevator_deg")):
        few = augmented_pitch_model(pitch_airframe, DEMO_FCS, outputs=names)
        assert few.outputs == names and few.states == full.states
        np.testing.assert_array_equal(few.A, full.A)
        np.testing.assert_array_equal(few.B, full.B)
        rows = [full.output_index(name) for name in names]
        np.testing.assert_array_equal(few.C, full.C[rows])


def test_the_demo_card_holds_this_model_and_the_laws_deadband(
    pitch_airframe: StateSpace, demo_cards: dict[str, ModelCard]
) -> None:
    card = demo_cards["longitudinal"]
    model = augmented_pitch_model(pitch_airframe, DEMO_FCS)
    assert card.drive == "stick" and card.model.states == model.states
    np.testing.assert_allclose(card.model.A, model.A, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(card.model.B, model.B, rtol=1e-12, atol=1e-15)
    assert card.deadbands == {"stick_pitch_in": DEMO_FCS.pitch.stick_deadband_in}
