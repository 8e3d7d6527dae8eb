"""The roll subsidence from a roll-rate response: the quick look's ``roll`` axis fits the
roll rate against the aileron with a real pole, and that pole is the roll mode (its time
constant the inverse), against a known transfer function simulated by scipy."""

import numpy as np
import pytest
from scipy import signal

from overplot.analysis.quicklook import axis_modes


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
