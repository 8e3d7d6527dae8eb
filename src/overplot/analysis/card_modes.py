"""A test point's modes from its model cards' eigenvalues: the short period, the Dutch roll
and the roll subsidence as the linear model predicts them (closed loop where the card is
stick-driven: its model holds the flight-control system).

A discrete card's eigenvalues ``z`` are mapped to the s-plane by ``s = ln(z) / dt``. A mode is
told by its eigenvector's share in the airframe states that carry it (the airframe's own
states: named without a block's dot; the airspeed scaled by the trim speed, so that a
perturbation in feet a second weighs as one in radians): the short period in angle of attack
and pitch rate, the Dutch roll in sideslip and yaw rate, the roll subsidence (a real pole) in
roll rate. Only natural frequencies within ``modes.WN_RANGE_RADPS`` are considered, which
leaves out the phugoid and spiral below and the actuators and filters above.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from overplot.analysis.modes import WN_RANGE_RADPS
from overplot.errors import ModelError
from overplot.lti.card import ModelCard

MODE_STATES: dict[str, tuple[str, tuple[str, ...], bool]] = {
    "short_period": ("longitudinal", ("alpha_rad", "q_radps"), True),
    "dutch_roll": ("lateral", ("beta_rad", "r_radps"), True),
    "roll": ("lateral", ("p_radps",), False),
}
"""Per mode: the card's axis, the states it shows in, and whether it is oscillatory."""


@dataclass(frozen=True)
class CardMode:
    """One predicted mode: natural frequency, damping ratio (1 for a real pole) and, for a
    real pole, its time constant."""

    wn_radps: float
    zeta: float
    tau_s: float | None = None


def _s_plane(card: ModelCard) -> tuple[np.ndarray, np.ndarray]:
    model = card.model
    z, vectors = np.linalg.eig(model.A)
    if model.dt_s is None:
        return z.astype(np.complex128), vectors
    return np.log(z.astype(np.complex128)) / model.dt_s, vectors


def card_mode(card: ModelCard, mode: str) -> CardMode:
    """The ``mode`` (a key of ``MODE_STATES``) of ``card``'s model (a ModelError when it has
    none in range)."""
    _, wanted, oscillatory = MODE_STATES[mode]
    states = card.model.states
    airframe = [i for i, n in enumerate(states) if "." not in n]
    scale = np.array(
        [card.condition.get("vt_fps", 1.0) if states[i] == "vt_fps" else 1.0 for i in airframe]
    )
    shown = [airframe.index(states.index(n)) for n in wanted if n in states]
    if not shown:
        raise ModelError(f"card {card.testpoint!r} {card.axis}: no state {', '.join(wanted)}")
    poles, vectors = _s_plane(card)
    best: tuple[float, complex] | None = None
    for k, s in enumerate(poles):
        wn = abs(s)
        kind_ok = s.imag > 1e-9 if oscillatory else abs(s.imag) <= 1e-9 and s.real < 0
        if not kind_ok:  # one of each conjugate pair; a real pole for a real mode
            continue
        if not WN_RANGE_RADPS[0] <= wn <= WN_RANGE_RADPS[1]:
            continue
        v = np.abs(vectors[airframe, k]) / scale
        share = float(np.sum(v[shown] ** 2) / np.sum(v**2))
        if best is None or share > best[0]:
            best = (share, complex(s))
    if best is None:
        raise ModelError(f"card {card.testpoint!r} {card.axis}: no {mode} mode in range")
    s = best[1]
    wn = abs(s)
    if oscillatory:
        return CardMode(wn, -s.real / wn)
    return CardMode(wn, 1.0, tau_s=-1.0 / s.real)


def predicted_modes(cards: Mapping[str, ModelCard]) -> dict[str, CardMode]:
    """Every mode of ``MODE_STATES`` whose axis the test point's cards have."""
    return {
        mode: card_mode(cards[axis], mode)
        for mode, (axis, _, _) in MODE_STATES.items()
        if axis in cards
    }
