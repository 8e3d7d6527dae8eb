"""The simulator at another frame rate: JSBSim steps a whole number of times a frame, and the
rate changes how the flight is sampled, not the flight; a built-in aircraft keeps its FCS's."""

import numpy as np
import pytest

from overplot.aircraft.jsbsim.flight import JSBSimFlight
from overplot.aircraft.model import FlightCondition
from overplot.errors import AircraftError
from overplot.sim.pilot import script
from overplot.sim.run import fly, frame_period_s

C172 = FlightCondition(alt_ft=4000.0, vt_fps=180.0)


@pytest.mark.parametrize(("rate_hz", "steps"), [(40.0, 3), (25.0, 5), (120.0, 1)])
def test_a_frame_is_a_whole_number_of_jsbsim_steps(rate_hz: float, steps: int) -> None:
    # The c172x integrates at 120 Hz: 40 Hz is 3 of its steps; 25 Hz (4.8 of them) is 5
    # steps of 1/125 s, the longest that divide the frame and are no longer than its own.
    flight = JSBSimFlight("jsbsim:c172x", C172, dt_s=1.0 / rate_hz)
    assert flight.fdm.get_delta_t() * steps == pytest.approx(1.0 / rate_hz, rel=1e-12)
    assert flight.fdm.get_delta_t() <= 1.0 / 120.0 + 1e-15


def _sampled(rate_hz: float) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    flight = fly(script("lateral-doublets"), aircraft="jsbsim:c172x", condition=C172,
                 rate_hz=rate_hz, instrumented=False)  # fmt: skip
    t = np.array([t for t, _ in flight.frames])
    names = ("beta_deg", "p_dps", "r_dps", "phi_deg")
    return t, {c: np.array([v[c] for _, v in flight.frames]) for c in names}


def test_the_rate_samples_the_same_flight() -> None:
    (t25, y25), (t40, y40) = _sampled(25.0), _sampled(40.0)
    assert t25.size == 36 * 25 and t40.size == 36 * 40
    common = np.arange(0.0, 35.8, 0.2)  # times both rates sample
    for channel, trace in y40.items():
        a, b = np.interp(common, t25, y25[channel]), np.interp(common, t40, trace)
        # The pilot's shaping and the hold of his input per frame differ a little by rate.
        assert np.abs(a - b).max() < 0.03 * np.abs(b).max(), channel


def test_a_built_in_aircraft_flies_at_its_flight_control_systems_frame() -> None:
    assert frame_period_s("demo") == frame_period_s("demo", 40.0) == 0.025
    with pytest.raises(AircraftError, match="40 Hz, not 25 Hz"):
        frame_period_s("demo", 25.0)
