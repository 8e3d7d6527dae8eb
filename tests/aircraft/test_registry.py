"""The aircraft registry: names to models, and each model's trim and linearization.

References: Stevens, Lewis & Johnson, *Aircraft Control and Simulation*, 3rd ed. (2015),
Table 3.6-3 (the F-16 at 502 ft/s, sea level, xcg 0.35) and the short period at xcg 0.30
(-1.2039 +- 1.4922j, as in tests/cli/test_cli.py); JSBSim's own trim (FGTrim), driven here
through the jsbsim API directly.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import jsbsim
import numpy as np
import pytest

from overplot.aircraft.demo import DemoAircraft
from overplot.aircraft.f16 import F16
from overplot.aircraft.jsbsim.adapter import JSBSimAircraft
from overplot.aircraft.jsbsim.fdm import UnknownAircraftError, available_aircraft, quiet
from overplot.aircraft.model import (
    AircraftModel,
    FlightCondition,
    HasOwnLinearization,
    HasOwnTrim,
    HasSurfaceLimits,
    TrimPoint,
)
from overplot.aircraft.registry import (
    AIRCRAFT_NAMES,
    linearize_aircraft,
    make_aircraft,
    trim_aircraft,
)
from overplot.errors import AircraftError, OverplotError, TrimError, UnknownNameError
from overplot.lti.statespace import StateSpace

SEA_LEVEL_502 = FlightCondition(alt_ft=0.0, vt_fps=502.0)
LONGITUDINAL = ["vt_fps", "alpha_rad", "theta_rad", "q_radps"]


# -- names -------------------------------------------------------------------------------------
def test_f16_is_the_textbook_model_at_the_reference_cg() -> None:
    model = make_aircraft("f16")
    assert type(model) is F16 and model.name == "f16"
    assert model.xcg == 0.35 and model.weight_lb is None  # the textbook's reference


def test_demo_is_the_f16_at_the_aft_cg() -> None:
    model = make_aircraft("demo")
    assert type(model) is DemoAircraft and model.name == "demo"
    assert model.xcg == 0.45  # aircraft/demo.py: statically unstable, as the X-29A


def test_jsbsim_names_give_the_jsbsim_aircraft() -> None:
    model = make_aircraft("jsbsim:f16")
    assert isinstance(model, JSBSimAircraft) and model.name == "jsbsim:f16"


@pytest.mark.parametrize("name", ["f16", "demo"])
def test_cg_and_weight_reach_the_model(name: str) -> None:
    model = make_aircraft(name, xcg=0.3, weight_lb=25_000.0)
    assert isinstance(model, F16)
    assert (model.xcg, model.weight_lb) == (0.3, 25_000.0)


def test_jsbsim_aircraft_take_no_cg_or_weight() -> None:
    with pytest.raises(AircraftError, match="come from the JSBSim aircraft file"):
        make_aircraft("jsbsim:f16", xcg=0.3)


@pytest.mark.parametrize("name", ["x29", "F16", "", "jsbsim"])
def test_an_unknown_name_is_one_error_listing_the_known_ones(name: str) -> None:
    with pytest.raises(AircraftError) as caught:
        make_aircraft(name)
    message = str(caught.value)
    assert f"unknown aircraft {name!r}" in message
    for known in AIRCRAFT_NAMES:
        assert known in message
    assert isinstance(caught.value, ValueError)


def test_an_unknown_jsbsim_aircraft_names_the_shipped_ones() -> None:
    with pytest.raises(
        UnknownAircraftError, match="JSBSim ships no aircraft named 'x29'"
    ) as caught:
        make_aircraft("jsbsim:x29")
    assert available_aircraft()[0] in str(caught.value)


# -- abilities ---------------------------------------------------------------------------------
def test_the_abilities_are_declared() -> None:
    f16, jsb = make_aircraft("f16"), make_aircraft("jsbsim:f16")
    assert isinstance(f16, HasSurfaceLimits) and not isinstance(jsb, HasSurfaceLimits)
    assert isinstance(jsb, HasOwnTrim) and isinstance(jsb, HasOwnLinearization)
    assert not isinstance(f16, HasOwnTrim) and not isinstance(f16, HasOwnLinearization)


class _MarkedF16(F16, HasOwnTrim, HasOwnLinearization):
    """The F-16 with a trim and a linearization of its own that say they were called."""

    def trim(self, condition: FlightCondition) -> TrimPoint:
        return TrimPoint("marked", condition, {}, {}, {}, residual=0.0, notes=("own trim",))

    def linearize(
        self,
        trim_point: TrimPoint,
        *,
        states: Sequence[str] | None = None,
        inputs: Sequence[str] | None = None,
        outputs: Sequence[str] | None = None,
    ) -> StateSpace:
        return StateSpace(
            [[-1.0]], [[1.0]], [[1.0]], [[0.0]], states=["own_x"], inputs=["u"], outputs=["y"]
        )


def test_an_aircraft_with_its_own_trim_and_linearization_uses_them() -> None:
    model: AircraftModel = _MarkedF16()
    point = trim_aircraft(model, SEA_LEVEL_502)
    assert point.notes == ("own trim",)
    assert linearize_aircraft(model, point).states == ("own_x",)


# -- trims: the generic one for the F-16, JSBSim's for a JSBSim aircraft ------------------------
def test_the_f16_gets_the_generic_trim_table_3_6_3() -> None:
    point = trim_aircraft(make_aircraft("f16"), SEA_LEVEL_502)
    # Table 3.6-3, xcg 0.35: alpha = theta = 0.03691 rad, throttle 0.1385, elevator -0.7588.
    assert point.state["alpha_rad"] == pytest.approx(0.03691, abs=5e-6)
    assert point.state["theta_rad"] == pytest.approx(0.03691, abs=5e-6)
    assert point.controls["throttle"] == pytest.approx(0.1385, abs=5e-5)
    assert point.controls["elevator_deg"] == pytest.approx(-0.7588, abs=5e-5)
    assert point.state["pow_pct"] > 0.0  # the engine state trimmed too


def test_the_f16_gets_the_generic_linearization_short_period() -> None:
    model = make_aircraft("f16", xcg=0.3)
    point = trim_aircraft(model, replace(SEA_LEVEL_502, xcg=0.3))
    poles = linearize_aircraft(model, point, states=LONGITUDINAL).poles()
    short_period = poles[np.argmax(np.abs(poles.imag))]
    assert short_period.real == pytest.approx(-1.2039, abs=5e-5)
    assert abs(short_period.imag) == pytest.approx(1.4922, abs=5e-5)


def test_a_jsbsim_aircraft_gets_jsbsims_own_trim() -> None:
    condition = FlightCondition(alt_ft=10_000.0, vt_fps=600.0)
    point = trim_aircraft(make_aircraft("jsbsim:f16"), condition)
    with quiet():  # the reference: JSBSim's FGTrim, set up by hand
        fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
        assert fdm.load_model("f16")
        fdm.disable_output()
        fdm["ic/terrain-elevation-ft"] = -10_000.0
        fdm["ic/lat-geod-rad"] = math.radians(45.0)
        fdm["gear/gear-cmd-norm"] = 0.0
        fdm["propulsion/set-running"] = -1
        fdm["ic/h-sl-ft"] = condition.alt_ft
        fdm["ic/vt-fps"] = condition.vt_fps
        fdm["ic/gamma-rad"] = 0.0
        fdm["fcs/throttle-cmd-norm"] = 0.5
        assert fdm.run_ic()
        fdm.do_trim(1)
    assert point.state["alpha_rad"] == pytest.approx(fdm["aero/alpha-rad"], abs=1e-6)
    assert point.state["theta_rad"] == pytest.approx(fdm["attitude/theta-rad"], abs=1e-6)
    assert point.controls["throttle"] == pytest.approx(fdm["fcs/throttle-cmd-norm"], abs=1e-5)
    elevator_deg = math.degrees(fdm["fcs/elevator-pos-rad"])
    assert point.controls["elevator_deg"] == pytest.approx(elevator_deg, abs=1e-4)
    assert "pow_pct" not in point.state  # no engine state: not the generic trim's F-16 states


@pytest.mark.parametrize(
    ("fields", "said"),
    [
        ({"alt_ft": 200_000.0, "vt_fps": 502.0}, "alt_ft = 200000.0: must be from -16404.2"),
        ({"alt_ft": -100_000.0, "vt_fps": 502.0}, "alt_ft = -100000.0"),
        ({"alt_ft": float("nan"), "vt_fps": 502.0}, "alt_ft = nan"),
        ({"alt_ft": 0.0, "vt_fps": -502.0}, "vt_fps = -502.0: must be a positive number"),
        ({"alt_ft": 0.0, "vt_fps": float("inf")}, "vt_fps = inf"),
        ({"alt_ft": 0.0, "mach": float("nan")}, "mach = nan"),
        ({"alt_ft": 0.0, "vt_fps": 502.0, "xcg": 2.0}, "xcg = 2.0"),
        ({"alt_ft": 0.0, "vt_fps": 502.0, "weight_lb": 0.0}, "weight_lb = 0.0"),
        ({"alt_ft": 0.0, "vt_fps": 502.0, "pull_up_radps": 1e308}, "pull_up_radps = 1e+308"),
        ({"alt_ft": 0.0, "vt_fps": 502.0, "turn_rate_radps": float("nan")}, "turn_rate_radps"),
    ],
)
def test_a_flight_condition_checks_itself(fields: dict[str, float], said: str) -> None:
    """The one check of a condition, against the standard atmosphere's range (-5 km to
    20 km geopotential), whoever builds it."""
    with pytest.raises(AircraftError) as caught:
        FlightCondition(**fields)  # type: ignore[arg-type]
    assert said in str(caught.value) and isinstance(caught.value, OverplotError)


@pytest.mark.parametrize("vt_fps", [5e-324, 1e300])
def test_a_condition_beyond_the_models_arithmetic_is_a_trim_error(vt_fps: float) -> None:
    with pytest.raises(TrimError, match="not finite from any starting point"):
        trim_aircraft(make_aircraft("f16"), FlightCondition(alt_ft=0.0, vt_fps=vt_fps))


def test_linearization_names_are_checked_whichever_linearizes() -> None:
    model = make_aircraft("f16")
    point = trim_aircraft(model, SEA_LEVEL_502)
    with pytest.raises(UnknownNameError, match="no state named bogus_rad; the states are vt_fps"):
        linearize_aircraft(model, point, states=["vt_fps", "bogus_rad"])
    with pytest.raises(UnknownNameError, match="no output named bogus_deg"):
        linearize_aircraft(model, point, outputs=["bogus_deg"])
