"""The closed-loop nonlinear aircraft (fcs/closed_loop.py) stepped directly: a trim is an
equilibrium, a small stick step is the augmented linear model's response, and the delays and
limits of the description are where it says."""

from dataclasses import replace

import numpy as np
import pytest

from overplot.channels import PRIMARY_SURFACES
from overplot.fcs.closed_loop import ClosedLoopAircraft
from overplot.fcs.demo import DEMO_FCS
from overplot.fcs.description import FlightControlSystem
from overplot.fcs.linear import augmented_pitch_model
from overplot.lti.simulate import simulate
from overplot.lti.statespace import StateSpace

NEUTRAL = {"stick_pitch_in": 0.0, "stick_roll_in": 0.0, "pedal_in": 0.0}
ELEVATOR = PRIMARY_SURFACES.index("elevator_deg")


class Recorded(ClosedLoopAircraft):
    """Notes the elevator's (time, position, rate) after every fine step."""

    def __init__(self, *args: object, **options: object) -> None:
        super().__init__(*args, **options)  # type: ignore[arg-type]
        self.fine: list[tuple[float, float, float]] = []

    def after_fine_step(self) -> None:
        self.fine.append((self.t_s, *self.actuator_state[ELEVATOR]))


def fly_stick(loop: ClosedLoopAircraft, stick: np.ndarray) -> list[dict[str, float]]:
    """The true outputs and the surfaces at each frame instant, as telemetry samples them."""
    frames = []
    for s in stick:
        values = loop.true_outputs()
        values.update({name: loop.actuator_state[i][0] for i, name in enumerate(PRIMARY_SURFACES)})
        frames.append(values)
        loop.advance_frame({**NEUTRAL, "stick_pitch_in": float(s)})
    return frames


def test_a_trimmed_aircraft_stays_trimmed_hands_off(demo_trim) -> None:
    loop = ClosedLoopAircraft(demo_trim.aircraft, DEMO_FCS, demo_trim.point)
    start, outputs = loop.x.copy(), loop.true_outputs()
    frames = 200
    for _ in range(frames):
        loop.advance_frame(NEUTRAL)
    assert loop.t_s == pytest.approx(frames * DEMO_FCS.dt_s, abs=1e-12)
    states = loop.aircraft.state_names
    moved = dict(zip(states, loop.x - start, strict=True))
    # Level flight: north at the trimmed speed, nothing else changes.
    assert moved.pop("pn_ft") == pytest.approx(outputs["vt_fps"] * loop.t_s, rel=1e-9)
    assert max(abs(v) for v in moved.values()) < 1e-9, moved
    for i, surface in enumerate(PRIMARY_SURFACES):
        assert loop.actuator_state[i] == pytest.approx(
            [demo_trim.point.controls[surface], 0.0], abs=1e-9
        )
    assert loop.finite


def test_a_small_stick_step_is_the_augmented_linear_models_step(
    demo_trim, pitch_airframe: StateSpace
) -> None:
    stick = np.zeros(160)
    stick[20:] = 0.3  # 0.25 in past the deadband: about 2 deg/s of pitch rate
    loop = ClosedLoopAircraft(demo_trim.aircraft, DEMO_FCS, demo_trim.point)
    flown = fly_stick(loop, stick)
    model = augmented_pitch_model(pitch_airframe, DEMO_FCS)
    linear = simulate(
        model, stick, deadbands={"stick_pitch_in": DEMO_FCS.pitch.stick_deadband_in}
    ).outputs
    for channel in ("alpha_deg", "q_dps", "theta_deg", "nz_g", "elevator_deg"):
        nonlinear = np.array([f[channel] - flown[0][channel] for f in flown])
        predicted = linear[:, model.output_index(channel)]
        peak = np.max(np.abs(predicted))
        assert peak > 0.1, channel  # the step did move it
        assert np.max(np.abs(nonlinear - predicted)) < 0.05 * peak, channel
        assert np.all(nonlinear[:21] == pytest.approx(0.0, abs=1e-9))  # still before the step


@pytest.mark.parametrize("fcs", [DEMO_FCS, replace(DEMO_FCS, computation_frames=2)])
def test_the_elevator_waits_the_laws_frames_and_the_transport_delay(
    demo_trim, fcs: FlightControlSystem
) -> None:
    loop = Recorded(demo_trim.aircraft, fcs, demo_trim.point)
    trim_deg = demo_trim.point.controls["elevator_deg"]
    step_at = 8
    stick = np.zeros(step_at + 4 + fcs.computation_frames)
    stick[step_at:] = 1.0
    fly_stick(loop, stick)
    # The stick is sampled at frame k; the prefilter (zero-order hold of a lag) answers at
    # k + 1, the computation delay adds its frames, then the command is command_delay_s late.
    arrives_s = (step_at + 1 + fcs.computation_frames) * fcs.dt_s + fcs.command_delay_s
    still = [p for t, p, _ in loop.fine if t <= arrives_s + 1e-9]
    moving = [p for t, p, _ in loop.fine if t > arrives_s + 1e-9]
    assert all(p == trim_deg for p in still)
    assert moving[0] != trim_deg


def test_a_sharp_rap_rides_the_rate_limit_and_never_passes_it(demo_trim) -> None:
    loop = Recorded(demo_trim.aircraft, DEMO_FCS, demo_trim.point)
    stick = np.zeros(80)
    stick[8:14] = -3.0  # a 0.15 s rap of 3 in: asks for about 90 deg/s
    fly_stick(loop, stick)
    limit = DEMO_FCS.actuators["elevator_deg"].rate_limit_dps
    t_s, position, rate = (np.array(v) for v in zip(*loop.fine, strict=True))
    assert np.max(np.abs(rate)) == limit  # it sits on the limit, exactly
    assert np.sum(np.abs(rate) == limit) >= 10  # for a while (each fine step is 2.5 ms)
    assert np.max(np.abs(np.diff(position)) / np.diff(t_s)) <= limit * (1 + 1e-9)


def test_a_position_limit_stops_the_surface(demo_trim) -> None:
    actuators = {
        **DEMO_FCS.actuators,
        "elevator_deg": replace(DEMO_FCS.actuators["elevator_deg"], min_deg=-2.0, max_deg=4.0),
    }
    loop = Recorded(demo_trim.aircraft, replace(DEMO_FCS, actuators=actuators), demo_trim.point)
    stick = np.zeros(60)
    stick[8:] = -3.0  # nose up: the elevator goes trailing edge up (negative) to its stop
    fly_stick(loop, stick)
    position = np.array([p for _, p, _ in loop.fine])
    assert np.min(position) == -2.0 and np.max(position) <= 4.0


def test_a_command_delay_off_the_fine_step_grid_is_refused(demo_trim) -> None:
    # 10 ms at 4 substeps of 6.25 ms is 1.6 steps: refused, not rounded.
    with pytest.raises(ValueError, match="command_delay_s 0.01 is not a whole number"):
        ClosedLoopAircraft(demo_trim.aircraft, DEMO_FCS, demo_trim.point, substeps=4)
    assert ClosedLoopAircraft(demo_trim.aircraft, DEMO_FCS, demo_trim.point, substeps=5).h_s == (
        pytest.approx(0.005)
    )
