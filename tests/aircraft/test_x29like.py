"""The x29like airframe: the demo's F-16 at xcg 0.45 with an added canard and strake flap.
Its added effectiveness against the kernel's build-up in closed form, each effector's sign,
its ganged trim, and its static instability against an independent linearization."""

import json
from importlib import resources

import numpy as np
import pytest
import scipy.linalg

from overplot.aircraft import x29like
from overplot.aircraft.demo import DemoAircraft
from overplot.aircraft.model import FlightCondition
from overplot.aircraft.registry import linearize_aircraft, make_aircraft, trim_aircraft

CONDITION = FlightCondition(vt_fps=600.0, alt_ft=10000.0)
PITCH = ("vt_fps", "alpha_rad", "theta_rad", "q_radps")


@pytest.fixture(scope="module")
def trimmed():
    aircraft = make_aircraft("x29like")
    return aircraft, trim_aircraft(aircraft, CONDITION)


def state_and_controls(aircraft, point):
    x = np.array([point.state[n] for n in aircraft.state_names])
    u = np.array([point.controls[n] for n in aircraft.control_names])
    return x, u


def test_it_is_registered_with_six_controls_and_flies_the_demo_airframe() -> None:
    aircraft = make_aircraft("x29like")
    assert aircraft.name == "x29like" and aircraft.xcg == DemoAircraft().xcg
    assert aircraft.control_names == ("throttle", "flap_deg", "aileron_deg", "rudder_deg",
                                      "canard_deg", "strake_deg")  # fmt: skip
    # With canard and strake at zero, the flaperon in the elevator's place: the demo exactly.
    rng = np.random.default_rng(7)
    x = np.array([600, 0.05, 0.01, 0.1, 0.05, 0, 0.1, 0.05, -0.02, 0, 0, 10000, 30.0])
    for _ in range(5):
        u4 = np.array([0.3, *rng.uniform(-10, 10, 3)])
        u6 = np.array([*u4, 0.0, 0.0])
        assert np.array_equal(aircraft.derivatives(x, u6), DemoAircraft().derivatives(x, u4))
        assert np.array_equal(aircraft.outputs(x, u6), DemoAircraft().outputs(x, u4))


def test_the_added_effectiveness_is_the_stated_lift_and_moment(trimmed) -> None:
    """Closed form: the rounded moment equation's qdot = qbar S cbar c7 Cm, Cm taking the
    canard's moment about the reference CG and its lift carried to the CG 0.45 (the kernel's
    ``Cm += CZ (xcgr - xcg)``); alpha-dot's lift term is rm qbar S / vt per unit of CL."""
    aircraft, point = trimmed
    x, u = state_and_controls(aircraft, point)
    c = json.loads(resources.files("overplot.aircraft").joinpath(
        "data/f16_model_constants.json").read_text())  # fmt: skip
    geometry, rounded = c["geometry"], c["mass_inertia"]["aerobench_rounded"]
    qbar = point.outputs["qbar_psf"]
    qs = qbar * geometry["S_ft2"]
    lever = geometry["xcgr_frac_cbar"] - aircraft.xcg
    for surface, cl, cm in (
        ("canard_deg", x29like.CL_CANARD_PER_DEG, x29like.CM_CANARD_PER_DEG),
        ("strake_deg", x29like.CL_STRAKE_PER_DEG, x29like.CM_STRAKE_PER_DEG),
    ):
        i = aircraft.control_names.index(surface)
        step = np.zeros_like(u)
        step[i] = 0.5
        d = (aircraft.derivatives(x, u + step) - aircraft.derivatives(x, u - step)) / 1.0
        q_dot = qs * geometry["cbar_ft"] * rounded["c7"] * (cm - cl * lever)
        assert d[7] == pytest.approx(q_dot, rel=1e-9), surface
        alpha = point.state["alpha_rad"]
        alpha_dot = -rounded["rm_1_per_slug"] * qs * cl * np.cos(alpha) / point.state["vt_fps"]
        assert d[1] == pytest.approx(alpha_dot, rel=1e-6), surface


@pytest.mark.parametrize(("surface", "pitches"), [("canard_deg", "up"), ("flap_deg", "down"),
                                                  ("strake_deg", "down")])  # fmt: skip
def test_each_effector_pitches_its_way(trimmed, surface: str, pitches: str) -> None:
    aircraft, point = trimmed
    model = linearize_aircraft(aircraft, point, states=PITCH, inputs=(surface,))
    m_delta = model.B[PITCH.index("q_radps"), 0]  # the trim moment derivative, rad/s² per deg
    assert (m_delta > 0) == (pitches == "up") and abs(m_delta) > 1e-3


def test_the_trim_moves_the_three_effectors_by_the_gang(trimmed) -> None:
    aircraft, point = trimmed
    assert point.residual < 1e-6 and point.aircraft == "x29like"
    command = point.controls["flap_deg"] / x29like.PITCH_GANG["flap_deg"]
    for surface, gain in x29like.PITCH_GANG.items():
        assert point.controls[surface] == pytest.approx(gain * command, abs=1e-12)
    x, u = state_and_controls(aircraft, point)
    rows = [aircraft.state_names.index(n) for n in ("vt_fps", "alpha_rad", "q_radps")]
    assert np.max(np.abs(aircraft.derivatives(x, u)[rows])) < 1e-6


def test_the_bare_airframe_is_statically_unstable(trimmed) -> None:
    """A positive real short-period root, from overplot's linearization and from a plain
    central difference of the derivatives, both by scipy's eig."""
    aircraft, point = trimmed
    model = linearize_aircraft(aircraft, point, states=PITCH, inputs=("canard_deg",))
    x, u = state_and_controls(aircraft, point)
    index = [aircraft.state_names.index(n) for n in PITCH]
    jacobian = np.empty((4, 4))
    for j, k in enumerate(index):
        h = 1e-4 * max(1.0, abs(x[k]))
        up, down = x.copy(), x.copy()
        up[k] += h
        down[k] -= h
        jacobian[:, j] = (aircraft.derivatives(up, u) - aircraft.derivatives(down, u))[index] / (
            2 * h
        )
    ours, plain = scipy.linalg.eigvals(model.A), scipy.linalg.eigvals(jacobian)
    unstable = max(s.real for s in ours if abs(s.imag) < 1e-9)
    assert unstable > 1.0
    assert unstable == pytest.approx(max(s.real for s in plain if abs(s.imag) < 1e-9), rel=1e-3)
