"""The compiled closed loop (fcs/compiled_loop.py) against the Python one it is built from:
the same flight, through the actuators' rate limits and a position stop, on the demo's one
pitch effector and x29like's three ganged ones, equal to 1e-9 frame by frame."""

import numpy as np
import pytest

from overplot.aircraft.model import FlightCondition
from overplot.aircraft.registry import make_aircraft, trim_aircraft
from overplot.channels import PILOT_CONTROLS
from overplot.compare.nonlinear import NonlinearPredictor
from overplot.fcs.closed_loop import ClosedLoopAircraft
from overplot.fcs.compiled_loop import CompiledClosedLoop
from overplot.fcs.demo import flight_control_system
from overplot.fcs.hardware import limits_reached

FRAMES = 360


def pilot_history() -> np.ndarray:
    """A pitch doublet, a 3-inch rap (into the rate limit), a roll pulse, a pedal doublet
    and a pedal step past the rudder's stop."""
    p = np.zeros((FRAMES, len(PILOT_CONTROLS)))
    p[20:40, 0], p[40:60, 0], p[120:126, 0] = 0.5, -0.5, -3.0
    p[170:190, 1] = 0.5
    p[220:240, 2], p[240:260, 2] = 0.5, -0.5
    p[290:330, 2] = 6.0  # 36 deg of rudder asked, against its 30 deg stop
    return p


@pytest.mark.parametrize("aircraft", ["demo", "x29like"])
def test_the_compiled_loop_flies_the_python_loop(aircraft: str) -> None:
    model, fcs = make_aircraft(aircraft), flight_control_system(aircraft)
    point = trim_aircraft(model, FlightCondition(alt_ft=10000.0, vt_fps=600.0))
    python = ClosedLoopAircraft(model, fcs, point)
    compiled = CompiledClosedLoop(python)
    pilot = pilot_history()
    got = compiled.fly(pilot)
    expected, rate_hit, stop_hit = [], set(), set()
    for frame in pilot:
        y = model.outputs(python.x, python.u)
        expected.append([*y, *(s[0] for s in python.actuator_state)])
        python.advance_frame(dict(zip(PILOT_CONTROLS, frame.tolist(), strict=True)))
        for surface, (position, rate) in zip(python.surfaces, python.actuator_state, strict=True):
            on_rate, on_stop = limits_reached(fcs.actuators[surface], position, rate)
            rate_hit |= {surface} if on_rate else set()
            stop_hit |= {surface} if on_stop else set()
    assert rate_hit and stop_hit, (rate_hit, stop_hit)  # the flight saturates
    expected_array = np.array(expected)
    assert np.all(np.isfinite(expected_array))
    scale = np.maximum(1.0, np.abs(expected_array))
    assert np.max(np.abs(got - expected_array) / scale) < 1e-9
    np.testing.assert_allclose(compiled.x, python.x, rtol=1e-9, atol=1e-9)


def test_the_prediction_flies_compiled_on_the_kernel_airframes() -> None:
    predictor = NonlinearPredictor(
        "x29like", condition={"vt_fps": 600.0, "alt_ft": 10000.0}, outputs=("q_dps",)
    )
    predictor.reset({})
    assert predictor.compiled
