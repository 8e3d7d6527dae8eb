"""Default agreement tolerances per channel, where a test-point card gives none.

Where two tolerances are given, the less restrictive applies; ``rel`` is a fraction of the
channel's largest magnitude in the maneuver (14 CFR Part 60, Appendix A, Table A2A practice).
"""

from __future__ import annotations

from overplot.lti.card import Tolerance

# 14 CFR Part 60 Appendix A, Table A2A (airplane full flight simulators), time-history tests:
# short period +-1.5 deg pitch angle or +-2 deg/s pitch rate, +-0.10 g normal acceleration;
# roll response +-10 % or +-2 deg/s roll rate.
PART60: dict[str, Tolerance] = {
    "theta_deg": Tolerance(abs=1.5),
    "q_dps": Tolerance(abs=2.0),
    "nz_g": Tolerance(abs=0.10),
    "p_dps": Tolerance(abs=2.0, rel=0.10),
}

# overplot's own choices for channels the table above does not cover, of the same order as
# its neighbours (they are not Part 60 figures): angle of attack like pitch angle, yaw rate
# like roll rate, bank angle like pitch angle, lateral load like normal load. Sideslip
# excursions in a lateral maneuver are a few degrees, so its band is narrower: one as wide as
# pitch angle's would accept almost any sideslip prediction.
OVERPLOT_CHOICES: dict[str, Tolerance] = {
    "alpha_deg": Tolerance(abs=1.5),
    "beta_deg": Tolerance(abs=0.5, rel=0.10),
    "r_dps": Tolerance(abs=2.0, rel=0.10),
    "phi_deg": Tolerance(abs=1.5, rel=0.10),
    "ny_g": Tolerance(abs=0.10),
}

DEFAULT_TOLERANCES: dict[str, Tolerance] = {**OVERPLOT_CHOICES, **PART60}
