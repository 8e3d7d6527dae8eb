"""Until the simulator's telemetry carries the canard, flaperon and strake flap (issue 20's
x29like maneuvers), flying the x29like is one clear refusal, not a KeyError mid-flight."""

import pytest

from overplot.errors import AircraftError
from overplot.sim.pilot import Input, Script
from overplot.sim.run import fly


def test_the_simulator_refuses_surfaces_its_telemetry_lacks() -> None:
    plan = Script("doublet", "test", 1.0, (Input("doublet", "stick_pitch_in", 0.2, 0.5, 0.5),),
                  vt_fps=600.0, alt_ft=10000.0)  # fmt: skip
    with pytest.raises(AircraftError, match="canard_deg, flap_deg, strake_deg"):
        fly(plan, aircraft="x29like", instrumented=False)
