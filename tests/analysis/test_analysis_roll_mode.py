"""The roll subsidence from a roll-rate response: the quick look's ``roll`` axis fits the
roll rate against the aileron with a real pole, and that pole is the roll mode (its time
constant the inverse), against a known transfer function simulated by scipy."""

import numpy as np
import pytest
from scipy import signal

from overplot.analysis.card_modes import fitted_mode, script_probes
from overplot.analysis.quicklook import axis_modes
from overplot.bank.bank import ModelBank

DEMO_TP2 = "DEMO-TP2-500FPS-H05K"


@pytest.mark.parametrize("tau_s", [0.3, 0.6, 1.2])
def test_the_fits_real_pole_is_the_roll_mode(tau_s: float) -> None:
    t = np.arange(0.0, 12.0, 0.025)
    u = np.where((t >= 1.0) & (t < 2.0), 5.0, 0.0) - np.where((t >= 2.0) & (t < 3.0), 5.0, 0.0)
    # p / aileron: the roll mode, and the Dutch roll as the roll rate sees it
    wn, zeta = 2.8, 0.12
    roll = signal.lti([-20.0], [tau_s, 1.0])
    dutch = signal.lti([0.6, 0.0], [1.0, 2.0 * zeta * wn, wn**2])
    p = signal.lsim(roll, u, t)[1] + signal.lsim(dutch, u, t)[1]
    found = axis_modes(t, {"aileron_deg": u}, {"flight": {"p_dps": p}}, axis="roll")
    assert (found.input, found.channel) == ("aileron_deg", "p_dps")
    mode = found.modes["flight"]
    assert mode.pole_radps is not None
    # the fitted pole against the simulated system's own, as scipy computes it (-1/tau)
    (true_pole,) = roll.poles
    assert mode.pole_radps == pytest.approx(-true_pole.real, rel=0.02)
    assert mode.wn_radps == pytest.approx(wn, rel=0.02)
    assert mode.zeta == pytest.approx(zeta, abs=0.02)


def test_a_roll_mode_slower_than_the_fits_range_is_no_estimate() -> None:
    """A time constant of 100 s over a 12 s window: the fit's pole runs to its lower edge
    (0.05 rad/s, 20 s), and says so, rather than reporting the edge as the roll mode."""
    t = np.arange(0.0, 12.0, 0.025)
    u = np.where((t >= 1.0) & (t < 2.0), 5.0, 0.0) - np.where((t >= 2.0) & (t < 3.0), 5.0, 0.0)
    slow = signal.lti([-2.0], [100.0, 1.0])
    dutch = signal.lti([0.6, 0.0], [1.0, 2.0 * 0.12 * 2.8, 2.8**2])
    p = signal.lsim(slow, u, t)[1] + signal.lsim(dutch, u, t)[1]
    mode = axis_modes(t, {"aileron_deg": u}, {"flight": {"p_dps": p}}, axis="roll").modes["flight"]
    assert "pole" in mode.at_bound


def test_a_fit_inside_its_range_is_not_at_a_bound() -> None:
    t = np.arange(0.0, 12.0, 0.025)
    u = np.where((t >= 1.0) & (t < 2.0), 5.0, 0.0) - np.where((t >= 2.0) & (t < 3.0), 5.0, 0.0)
    roll = signal.lti([-20.0], [0.6, 1.0])
    dutch = signal.lti([0.6, 0.0], [1.0, 2.0 * 0.12 * 2.8, 2.8**2])
    p = signal.lsim(roll, u, t)[1] + signal.lsim(dutch, u, t)[1]
    mode = axis_modes(t, {"aileron_deg": u}, {"flight": {"p_dps": p}}, axis="roll").modes["flight"]
    assert mode.at_bound == ()


# DEMO-TP2's roll rate to aileron (its card's lateral model, rounded): the Dutch roll's poles
# all but cancelled by the roll rate's zeros, the spiral's near the origin by one there (not
# quite: a small slow term is left), the roll mode at -3.08 rad/s.
TP2_ZEROS = [-0.343 + 2.605j, -0.343 - 2.605j, 0.0027]
TP2_POLES = [-3.084, -0.348 + 2.576j, -0.348 - 2.576j, -0.018]
TP2_GAIN = -36.0


def _pulse(t: np.ndarray) -> np.ndarray:
    """The demo script's lateral stick pulse (0.5 s) after 3 s at rest, on the aileron."""
    return np.where((t >= 3.0) & (t < 3.5), 0.6, 0.0)


def test_the_roll_mode_is_found_where_the_dutch_roll_is_cancelled_and_the_spiral_left() -> None:
    """With nothing of the Dutch roll in the roll rate, the fit's pair was spent on the roll
    mode and its real pole on the spiral's slow remainder (0.8 rad/s from this very system,
    or 6.6); the spiral's integrator in the basis leaves the real pole to the roll mode."""
    t = np.arange(0.0, 11.5, 0.025)
    system = signal.lti(TP2_ZEROS, TP2_POLES, TP2_GAIN)
    p = signal.lsim(system, _pulse(t), t)[1]  # the input linear between samples: measured
    mode = axis_modes(t, {"aileron_deg": _pulse(t)}, {"flight": {"p_dps": p}}, axis="roll")
    fitted = mode.modes["flight"]
    roll = min(system.poles.real)  # scipy's pole of the system: the roll mode
    assert fitted.pole_radps == pytest.approx(-roll, rel=0.02)


def test_a_cards_fitted_roll_mode_is_its_eigenvalue(demo_bank: ModelBank) -> None:
    """DEMO-TP2's card (surface-driven lateral, ZOH at 40 Hz), fitted as a next point is: the
    roll pole against the card's own, computed here from its discrete eigenvalues (the fit
    gave 0.80 rad/s against 3.08)."""
    card = demo_bank.cards(DEMO_TP2)["lateral"]
    fitted = fitted_mode(card, "roll", script_probes()["roll"])
    s = np.log(np.linalg.eigvals(card.model.A).astype(complex)) / card.model.dt_s
    roll = min(v.real for v in s if abs(v.imag) < 1e-9)
    assert fitted.wn_radps == pytest.approx(-roll, rel=0.01)


def test_the_rudder_is_fitted_beside_the_aileron() -> None:
    """The roll rate driven by the aileron and by the rudder (a pedal doublet after the
    pulse, through the same poles): fitted on the aileron alone, the rudder's roll rate is
    ascribed to it; beside it, the real pole is the roll mode, scipy's pole of the system."""
    t = np.arange(0.0, 12.0, 0.025)
    aileron = _pulse(t)
    rudder = np.where((t >= 6.0) & (t < 6.8), 5.0, 0.0) - np.where((t >= 6.8) & (t < 7.6), 5.0, 0.0)
    poles = [-3.0, -0.35 + 2.6j, -0.35 - 2.6j]
    from_aileron = signal.lti([-0.4 + 2.0j, -0.4 - 2.0j], poles, -30.0)
    from_rudder = signal.lti([-1.5], poles, 4.0)
    p = signal.lsim(from_aileron, aileron, t)[1] + signal.lsim(from_rudder, rudder, t)[1]
    inputs = {"aileron_deg": aileron, "rudder_deg": rudder}
    mode = axis_modes(t, inputs, {"flight": {"p_dps": p}}, axis="roll").modes["flight"]
    assert mode.pole_radps == pytest.approx(-min(from_aileron.poles.real), rel=0.02)
    assert mode.quality > 0.999


def test_the_linear_source_is_fitted_with_the_zero_order_hold() -> None:
    """A discrete (zero-order-hold) model stepped on the samples, as the linear predictor is:
    fitted as the ``linear`` source, its roll pole is the continuous system's, as scipy's
    ``cont2discrete`` and ``dlsim`` make it."""
    t = np.arange(0.0, 11.5, 0.025)
    system = signal.lti(TP2_ZEROS, TP2_POLES, TP2_GAIN)
    ss = system.to_ss()
    a, b, c, d, _ = signal.cont2discrete((ss.A, ss.B, ss.C, ss.D), 0.025, method="zoh")
    p = signal.dlsim((a, b, c, d, 0.025), _pulse(t))[1][:, 0]
    found = axis_modes(t, {"aileron_deg": _pulse(t)}, {"linear": {"p_dps": p}}, axis="roll")
    assert found.modes["linear"].pole_radps == pytest.approx(-min(system.poles.real), rel=0.01)
