"""The JSBSim adapter, checked against JSBSim itself as the independent implementation.

The references are JSBSim's own time stepping (``fdm.run()``) and JSBSim's own linearization
(``FGLinearization``), driven here through the jsbsim API directly, not through the adapter.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import jsbsim
import numpy as np
import pytest

from overplot.aircraft.jsbsim.adapter import JSBSimAircraft
from overplot.aircraft.jsbsim.fdm import UnknownAircraftError, available_aircraft, quiet
from overplot.aircraft.jsbsim.mapping import CONTROL_NAMES, OUTPUT_NAMES, STATE_NAMES
from overplot.aircraft.jsbsim.trim import TRIM_RESIDUAL_TOLERANCE
from overplot.aircraft.model import AircraftModel, FlightCondition, TrimPoint
from overplot.errors import AircraftError, TrimError

# Aircraft tried, with a test point each: a fighter with a fly-by-wire FCS and a light piston
# single with direct linkages and a differential (asymmetric) aileron.
CONDITIONS = {
    "f16": FlightCondition(alt_ft=10_000.0, vt_fps=600.0),
    "c172x": FlightCondition(alt_ft=5_000.0, vt_fps=180.0),
}
SURFACES = {  # the properties each aircraft's aerodynamics read, from its XML
    "f16": {"elevator_deg": [("fcs/elevator-pos-rad", 1.0)],
            "aileron_deg": [("fcs/aileron-pos-rad", -1.0)],
            "rudder_deg": [("fcs/rudder-pos-rad", 1.0)]},
    "c172x": {"elevator_deg": [("fcs/elevator-pos-rad", 1.0)],
              "aileron_deg": [("fcs/left-aileron-pos-rad", -1.0),
                              ("fcs/right-aileron-pos-rad", 1.0)],
              "rudder_deg": [("fcs/rudder-pos-rad", 1.0)]},
}  # fmt: skip


@pytest.fixture(scope="module", params=sorted(CONDITIONS))
def aircraft(request: pytest.FixtureRequest) -> JSBSimAircraft:
    return JSBSimAircraft(request.param)


@pytest.fixture(scope="module")
def trimmed(aircraft: JSBSimAircraft) -> TrimPoint:
    return aircraft.trim(CONDITIONS[aircraft.name.removeprefix("jsbsim:")])


def vectors(tp: TrimPoint) -> tuple[np.ndarray, np.ndarray]:
    return (np.array([tp.state[n] for n in STATE_NAMES]),
            np.array([tp.controls[n] for n in CONTROL_NAMES]))  # fmt: skip


# -- a JSBSim instance set up by hand, the reference for the adapter ----------------------------
@pytest.fixture()
def raw_fdm(aircraft: JSBSimAircraft) -> Iterator[jsbsim.FGFDMExec]:
    with quiet():
        fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
        assert fdm.load_model(aircraft.name.removeprefix("jsbsim:"))
        fdm.disable_output()
        fdm["ic/terrain-elevation-ft"] = -10_000.0
        fdm["ic/lat-geod-rad"] = math.radians(45.0)
        fdm["gear/gear-cmd-norm"] = 0.0
        fdm["propulsion/set-running"] = -1
        yield fdm


def place(fdm: jsbsim.FGFDMExec, name: str, x: np.ndarray, u: np.ndarray) -> None:
    """Put a hand-made JSBSim at (x, u) with the surfaces held, FCS and engines steady.

    Uses JSBSim's wind-axis IC setters (vt, alpha, beta), unlike the adapter's body axes.
    """
    s = dict(zip(STATE_NAMES, x, strict=True))
    fdm["ic/h-sl-ft"] = s["alt_ft"]
    fdm["ic/vt-fps"] = s["vt_fps"]
    fdm["ic/alpha-rad"] = s["alpha_rad"]
    fdm["ic/beta-rad"] = s["beta_rad"]
    for key in ("phi", "theta"):
        fdm[f"ic/{key}-rad"] = s[f"{key}_rad"]
    fdm["ic/psi-true-rad"] = s["psi_rad"]
    for key in "pqr":
        fdm[f"ic/{key}-rad_sec"] = s[f"{key}_radps"]
    controls = dict(zip(CONTROL_NAMES, u, strict=True))
    for i in range(fdm.get_propulsion().get_num_engines()):
        fdm[f"fcs/throttle-cmd-norm[{i}]"] = controls["throttle"]
    pm = fdm.get_property_manager()
    for control, links in SURFACES[name].items():
        for prop, gain in links:
            node = pm.get_node(prop)
            assert node is not None, prop
            node.set_attribute(jsbsim.Attribute.WRITE, True)
            node.set_double_value(gain * math.radians(controls[control]))
            node.set_attribute(jsbsim.Attribute.WRITE, False)
    fdm.set_trim_status(True)  # FCS elements and engines at their steady state
    assert fdm.run_ic()
    fdm.get_propulsion().get_steady_state()
    assert fdm.run_ic()
    fdm.set_trim_status(False)
    assert fdm["aero/alpha-rad"] == pytest.approx(s["alpha_rad"], abs=1e-9)
    assert fdm["attitude/theta-rad"] == pytest.approx(s["theta_rad"], abs=1e-9)


def jsbsim_state(fdm: jsbsim.FGFDMExec) -> np.ndarray:
    """The state in adapter order, read from JSBSim (pn, pe from the start point)."""
    return np.array([
        fdm["velocities/vt-fps"], fdm["aero/alpha-rad"], fdm["aero/beta-rad"],
        fdm["attitude/phi-rad"], fdm["attitude/theta-rad"],
        math.remainder(fdm["attitude/psi-rad"], math.tau),
        fdm["velocities/p-rad_sec"], fdm["velocities/q-rad_sec"], fdm["velocities/r-rad_sec"],
        fdm["position/from-start-neu-n-ft"], fdm["position/from-start-neu-e-ft"],
        fdm["position/h-sl-ft"],
    ])  # fmt: skip


# -- the interface -----------------------------------------------------------------------------
def test_names_follow_the_contract(aircraft: JSBSimAircraft) -> None:
    assert isinstance(aircraft, AircraftModel)
    assert aircraft.state_names == STATE_NAMES
    assert aircraft.state_names == (
        "vt_fps", "alpha_rad", "beta_rad", "phi_rad", "theta_rad", "psi_rad",
        "p_radps", "q_radps", "r_radps", "pn_ft", "pe_ft", "alt_ft",
    )  # fmt: skip
    assert aircraft.control_names == ("throttle", "elevator_deg", "aileron_deg", "rudder_deg")
    assert aircraft.output_names == OUTPUT_NAMES
    assert aircraft.name.startswith("jsbsim:")


def test_the_prefix_is_accepted() -> None:
    assert JSBSimAircraft("jsbsim:f16").name == "jsbsim:f16"


@pytest.mark.parametrize("name", ["no-such-jet", "F16", ""])
def test_an_unknown_aircraft_is_refused_with_the_available_ones(name: str) -> None:
    with pytest.raises(UnknownAircraftError) as caught:
        JSBSimAircraft(name)
    message = str(caught.value)
    assert repr(name) in message
    assert available_aircraft()[0] in message
    assert isinstance(caught.value, KeyError) and isinstance(caught.value, ValueError)


def test_the_shipped_aircraft_are_listed() -> None:
    assert {"f16", "c172x", "737"} <= set(available_aircraft())


def test_an_aircraft_without_surfaces_is_refused() -> None:
    with pytest.raises(ValueError, match="moves no aerodynamic moment"):
        JSBSimAircraft("ball")


def test_jsbsim_says_nothing_on_the_console(capfd: pytest.CaptureFixture[str]) -> None:
    capfd.readouterr()
    model = JSBSimAircraft("f16")
    point = model.trim(CONDITIONS["f16"])
    x, u = vectors(point)
    model.derivatives(x, u)
    model.linearize(point)
    with pytest.raises(UnknownAircraftError):
        JSBSimAircraft("no-such-jet")
    with pytest.raises(TrimError):
        model.trim(FlightCondition(alt_ft=45_000.0, vt_fps=150.0))
    out, err = capfd.readouterr()
    assert (out, err) == ("", "")


def test_bad_vectors_are_refused(aircraft: JSBSimAircraft, trimmed: TrimPoint) -> None:
    x, u = vectors(trimmed)
    with pytest.raises(ValueError, match=r"shape \(11,\) but should be \(12,\)"):
        aircraft.derivatives(x[:-1], u)
    bad = u.copy()
    bad[1] = math.nan
    with pytest.raises(ValueError, match="elevator_deg"):
        aircraft.outputs(x, bad)
    slow = x.copy()
    slow[0] = 0.0
    with pytest.raises(ValueError, match="vt_fps"):
        aircraft.derivatives(slow, u)


# -- evaluation: purity and agreement with JSBSim's own time stepping -----------------------------
def perturbed(tp: TrimPoint) -> tuple[np.ndarray, np.ndarray]:
    x, u = vectors(tp)
    dx = dict.fromkeys(STATE_NAMES, 0.0)
    dx.update(vt_fps=15.0, alpha_rad=math.radians(2.0), beta_rad=math.radians(1.5),
              phi_rad=math.radians(10.0), theta_rad=math.radians(4.0), psi_rad=0.5,
              p_radps=0.05, q_radps=0.04, r_radps=-0.03, alt_ft=300.0)  # fmt: skip
    du = np.array([0.05, 1.0, -0.5, 0.7])
    return x + np.array([dx[n] for n in STATE_NAMES]), u + du


def test_evaluation_is_pure(aircraft: JSBSimAircraft, trimmed: TrimPoint) -> None:
    x1, u1 = vectors(trimmed)
    x2, u2 = perturbed(trimmed)
    first = aircraft.derivatives(x1, u1), aircraft.outputs(x1, u1)
    aircraft.derivatives(x2, u2)
    aircraft.trim(CONDITIONS[aircraft.name.removeprefix("jsbsim:")])
    again = aircraft.derivatives(x1, u1), aircraft.outputs(x1, u1)
    # Equal to round-off: JSBSim re-derives the geodetic position from the previous one.
    np.testing.assert_allclose(again[0], first[0], rtol=1e-13, atol=1e-12)
    np.testing.assert_allclose(again[1], first[1], rtol=1e-13, atol=1e-12)


def test_evaluation_does_not_remember_many_calls(aircraft: JSBSimAircraft) -> None:
    rng = np.random.default_rng(7)
    x = np.array([300.0, 0.05, 0.01, 0.1, 0.05, 0.3, 0.02, -0.01, 0.01, 0.0, 0.0, 8000.0])
    u = np.array([0.6, -1.0, 0.5, 0.3])
    first = aircraft.derivatives(x, u)
    for _ in range(50):
        aircraft.derivatives(x + rng.normal(size=12) * [30, .05, .03, .3, .1, 1, .1, .1, .1,
                                                          1e3, 1e3, 3e3],
                             u + rng.normal(size=4) * [0.05, 2, 2, 2])  # fmt: skip
    np.testing.assert_allclose(aircraft.derivatives(x, u), first, rtol=1e-13, atol=1e-12)


def test_derivatives_match_a_small_jsbsim_time_step(
    aircraft: JSBSimAircraft, trimmed: TrimPoint, raw_fdm: jsbsim.FGFDMExec
) -> None:
    name = aircraft.name.removeprefix("jsbsim:")
    x, u = perturbed(trimmed)
    place(raw_fdm, name, x, u)
    for integrator in ("rate/rotational", "rate/translational", "position/rotational",
                       "position/translational"):  # fmt: skip
        raw_fdm[f"simulation/integrator/{integrator}"] = 1  # rectangular (forward) Euler
    dt_s = 1e-4
    raw_fdm.set_dt(dt_s)
    x0 = jsbsim_state(raw_fdm)
    assert raw_fdm.run()
    stepped = (jsbsim_state(raw_fdm) - x0) / dt_s
    xdot = aircraft.derivatives(x, u)
    # Forward Euler over 1e-4 s: the differences are the O(dt) curvature of vt, alpha and
    # beta, and the transport rate of the local frame (v / R: 3e-5 rad/s at 600 ft/s) that
    # JSBSim's Euler-angle rates leave out but its integration of the attitude does not.
    scale = np.maximum(np.abs(xdot), 1.0)
    assert np.all(np.abs(stepped - xdot) <= 1e-3 * scale + 1e-4), dict(
        zip(STATE_NAMES, stepped - xdot, strict=True)
    )


def test_outputs_are_the_state_in_channel_units(
    aircraft: JSBSimAircraft, trimmed: TrimPoint
) -> None:
    x, u = perturbed(trimmed)
    s = dict(zip(STATE_NAMES, x, strict=True))
    y = dict(zip(OUTPUT_NAMES, aircraft.outputs(x, u), strict=True))
    for channel, state in (("alpha_deg", "alpha_rad"), ("beta_deg", "beta_rad"),
                           ("theta_deg", "theta_rad"), ("phi_deg", "phi_rad")):  # fmt: skip
        assert y[channel] == pytest.approx(math.degrees(s[state]), abs=1e-9)
    for axis in "pqr":
        assert y[f"{axis}_dps"] == pytest.approx(math.degrees(s[f"{axis}_radps"]), abs=1e-9)
    assert y["vt_fps"] == pytest.approx(s["vt_fps"], rel=1e-12)
    assert y["alt_ft"] == pytest.approx(s["alt_ft"], abs=1e-6)


# -- surfaces: the bypass and the sign conventions written in the docs ----------------------------
@pytest.mark.parametrize(
    ("control", "rate", "sign"),
    [("elevator_deg", "q_radps", -1.0),  # trailing edge down: nose down
     ("aileron_deg", "p_radps", -1.0),  # right trailing edge down: roll left (Stevens & Lewis)
     ("rudder_deg", "r_radps", -1.0)],  # trailing edge left: nose left
)  # fmt: skip
def test_surface_signs(
    aircraft: JSBSimAircraft, trimmed: TrimPoint, control: str, rate: str, sign: float
) -> None:
    x, u = vectors(trimmed)
    moved = u.copy()
    moved[CONTROL_NAMES.index(control)] += 2.0
    i = STATE_NAMES.index(rate)
    change = aircraft.derivatives(x, moved)[i] - aircraft.derivatives(x, u)[i]
    assert sign * change > 1e-3


@pytest.mark.parametrize(
    ("control", "rate"),
    [("elevator_deg", "q_radps"), ("aileron_deg", "p_radps"), ("rudder_deg", "r_radps")],
)
def test_each_surface_moves_the_f16_the_way_stevens_and_lewis_does(control: str, rate: str) -> None:
    """One channel, one sign: JSBSim's f16 and the textbook's F-16 (two implementations of
    the same aircraft) agree on which way each surface accelerates the aircraft."""
    from overplot.aircraft.registry import linearize_aircraft, make_aircraft, trim_aircraft

    condition = CONDITIONS["f16"]
    powers = []
    for name in ("jsbsim:f16", "f16"):
        model = make_aircraft(name)
        linear = linearize_aircraft(
            model,
            trim_aircraft(model, condition),
            states=[rate],
            inputs=[control],
            outputs=["vt_fps"],
        )
        powers.append(float(linear.B[0, 0]))
    assert powers[0] * powers[1] > 0, powers


def test_the_fcs_cannot_move_a_driven_surface(aircraft: JSBSimAircraft, trimmed: TrimPoint) -> None:
    x, u = perturbed(trimmed)  # rates and sideslip that the f16's feedback loops react to
    aircraft.derivatives(x, u)
    fdm = aircraft.fdm
    controls = dict(zip(CONTROL_NAMES, u, strict=True))
    for control, links in aircraft.surface_links.items():
        for link in links:
            assert fdm[link.prop] == pytest.approx(link.gain * math.radians(controls[control]))


# -- trim ------------------------------------------------------------------------------------
def test_trim_is_level_and_small(aircraft: JSBSimAircraft, trimmed: TrimPoint) -> None:
    assert trimmed.aircraft == aircraft.name
    assert trimmed.residual <= TRIM_RESIDUAL_TOLERANCE
    assert set(trimmed.state) == set(STATE_NAMES)
    assert set(trimmed.controls) == set(CONTROL_NAMES)
    assert set(trimmed.outputs) == set(OUTPUT_NAMES)
    condition = CONDITIONS[aircraft.name.removeprefix("jsbsim:")]
    assert trimmed.state["vt_fps"] == pytest.approx(condition.vt_fps, rel=1e-9)
    assert trimmed.state["alt_ft"] == pytest.approx(condition.alt_ft, abs=1e-6)
    assert trimmed.state["theta_rad"] == pytest.approx(trimmed.state["alpha_rad"], abs=1e-6)
    assert 0.0 < trimmed.controls["throttle"] < 1.0
    xdot = aircraft.derivatives(*vectors(trimmed))
    residual = np.linalg.norm(np.delete(xdot, [STATE_NAMES.index("pn_ft"),
                                               STATE_NAMES.index("pe_ft")]))  # fmt: skip
    assert trimmed.residual == pytest.approx(residual)


def test_outputs_at_trim(trimmed: TrimPoint) -> None:
    y, s = trimmed.outputs, trimmed.state
    # Level flight: one g. JSBSim divides by standard gravity; at 45 deg N the Earth's
    # rotation takes about 0.2 % off the apparent weight.
    assert y["nz_g"] == pytest.approx(1.0, abs=0.005)
    assert y["ny_g"] == pytest.approx(0.0, abs=0.005)
    assert y["alpha_deg"] == pytest.approx(math.degrees(s["alpha_rad"]), abs=1e-9)
    assert y["q_dps"] == 0.0
    assert y["qbar_psf"] > 0.0 and 0.0 < y["mach"] < 1.0


def test_a_trim_holds_under_jsbsim_own_time_stepping(
    aircraft: JSBSimAircraft, trimmed: TrimPoint, raw_fdm: jsbsim.FGFDMExec
) -> None:
    """The invariant of a trim: JSBSim, left alone for a second at it, stays there."""
    name = aircraft.name.removeprefix("jsbsim:")
    x, u = vectors(trimmed)
    place(raw_fdm, name, x, u)
    start = jsbsim_state(raw_fdm)
    with quiet():
        while raw_fdm.get_sim_time() < 1.0 - 1e-9:  # default dt, 1/120 s
            assert raw_fdm.run()
    drift = dict(zip(STATE_NAMES, jsbsim_state(raw_fdm) - start, strict=True))
    assert abs(drift["vt_fps"]) < 0.01
    for angle in ("alpha_rad", "beta_rad", "phi_rad", "theta_rad", "psi_rad"):
        assert abs(math.degrees(drift[angle])) < 0.01, angle
    for axis in ("p_radps", "q_radps", "r_radps"):
        assert abs(math.degrees(drift[axis])) < 0.01, axis
    assert abs(drift["alt_ft"]) < 0.1
    assert drift["pn_ft"] == pytest.approx(trimmed.state["vt_fps"], rel=0.01)


def test_a_trim_that_jsbsim_cannot_find_raises_with_the_residual() -> None:
    model = JSBSimAircraft("f16")
    condition = FlightCondition(alt_ft=45_000.0, vt_fps=150.0)
    with pytest.raises(TrimError, match=r"jsbsim:f16 at FlightCondition\(alt_ft=45000.0.*"
                                        r"JSBSim's trim failed.*residual \d"):  # fmt: skip
        model.trim(condition)


def test_turns_and_mass_changes_are_refused() -> None:
    model = JSBSimAircraft("f16")
    with pytest.raises(AircraftError, match="straight and level only, not a turn"):
        model.trim(FlightCondition(alt_ft=10_000.0, vt_fps=600.0, turn_rate_radps=0.1))
    with pytest.raises(ValueError, match=r"own mass properties \(weight 20630 lb"):
        model.trim(FlightCondition(alt_ft=10_000.0, vt_fps=600.0, weight_lb=25_000.0))


def test_mach_sets_the_speed() -> None:
    model = JSBSimAircraft("f16")
    point = model.trim(FlightCondition(alt_ft=20_000.0, mach=0.7))
    assert point.outputs["mach"] == pytest.approx(0.7, rel=1e-6)


# -- linearization -------------------------------------------------------------------------------
def test_linearization_has_the_named_shape(aircraft: JSBSimAircraft, trimmed: TrimPoint) -> None:
    full = aircraft.linearize(trimmed)
    assert full.dt_s is None
    assert (full.states, full.inputs, full.outputs) == (STATE_NAMES, CONTROL_NAMES, OUTPUT_NAMES)
    part = aircraft.linearize(trimmed, states=["alpha_rad", "q_radps"],
                              inputs=["elevator_deg"], outputs=["q_dps", "nz_g"])  # fmt: skip
    assert part.A.shape == (2, 2) and part.B.shape == (2, 1) and part.C.shape == (2, 2)
    np.testing.assert_array_equal(part.A, full.A[np.ix_([1, 7], [1, 7])])
    # The output q_dps is the state q in degrees: an exact row of C.
    assert part.C[0, 1] == pytest.approx(math.degrees(1.0), rel=1e-9)
    with pytest.raises(KeyError, match="no state named 'w_fps'"):
        aircraft.linearize(trimmed, states=["w_fps"])


def test_linearization_of_another_aircraft_is_refused(trimmed: TrimPoint) -> None:
    other = "c172x" if trimmed.aircraft == "jsbsim:f16" else "f16"
    with pytest.raises(ValueError, match="cannot linearize"):
        JSBSimAircraft(other).linearize(trimmed)


def test_short_period_agrees_with_jsbsim_fglinearization(
    aircraft: JSBSimAircraft, trimmed: TrimPoint, raw_fdm: jsbsim.FGFDMExec
) -> None:
    """JSBSim's own linearization (FGLinearization) of the same bare airframe."""
    name = aircraft.name.removeprefix("jsbsim:")
    x, u = vectors(trimmed)
    place(raw_fdm, name, x, u)
    dt_s = raw_fdm.get_delta_t()
    with quiet():
        reference = jsbsim.FGLinearization(raw_fdm)
    assert raw_fdm.get_delta_t() == 0.0  # FGLinearization leaves the time step at zero
    raw_fdm.set_dt(dt_s)
    longitudinal = [reference.x_names.index(n) for n in ("Vt", "Alpha", "Theta", "Q")]
    expected = np.linalg.eigvals(reference.system_matrix[np.ix_(longitudinal, longitudinal)])
    ours = aircraft.linearize(trimmed, states=["vt_fps", "alpha_rad", "theta_rad", "q_radps"])
    got = ours.poles()
    short_period = sorted(expected, key=abs)[-2:], sorted(got, key=abs)[-2:]
    np.testing.assert_allclose(sorted(short_period[1], key=lambda z: z.imag),
                               sorted(short_period[0], key=lambda z: z.imag),
                               rtol=1e-3)  # fmt: skip
    assert all(pole.real < 0.0 for pole in got)
