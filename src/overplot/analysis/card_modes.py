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

``fitted_mode`` is the other way, the one the trend compares (docs/campaign.md, "The
trend"): the card's response to a script's input, simulated and fitted by the very second-
order fit (``quicklook.axis_modes``) the flight and the models are fitted by at the flown
points; the eigenvalues read up to 0.2 more damping at Mach 0.9 than that fit of the same
model, which would make the next point look safer than the flown ones.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from overplot.analysis.modes import WN_RANGE_RADPS
from overplot.analysis.quicklook import axis_modes
from overplot.channels import MANEUVER_QUIET_S
from overplot.errors import ModelError
from overplot.lti.card import ModelCard
from overplot.lti.discretize import zoh
from overplot.lti.simulate import simulate
from overplot.sim.pilot import Input, demo_sequence

MODE_STATES: dict[str, tuple[str, tuple[str, ...], bool]] = {
    "short_period": ("longitudinal", ("alpha_rad", "q_radps"), True),
    "dutch_roll": ("lateral", ("beta_rad", "r_radps"), True),
    "roll": ("lateral", ("p_radps",), False),
}
"""Per mode: the card's axis, the states it shows in, and whether it is oscillatory."""

MODE_AXIS = {"short_period": "pitch", "dutch_roll": "dutch_roll", "roll": "roll"}
"""Per mode: the quick-look axis (``quicklook.AXIS_SIGNALS``) it is fitted on."""
MODE_CONTROLS = {
    "short_period": ("stick_pitch_in", "elevator_deg", "flap_deg"),
    "dutch_roll": ("pedal_in", "rudder_deg"),
    "roll": ("stick_roll_in", "aileron_deg"),
}
"""Per mode: the inputs a card may take it by, the pilot's first (a stick-driven card)."""
SETTLE_S = 8.0  # of response after the probe ends: the demo's lightest mode rings ~6 s


def script_probes() -> dict[str, Input]:
    """Per mode, the first input the campaign's script (``sim.pilot.demo_sequence``) flies
    on its pilot control: what the flown maneuvers' models were fitted on."""
    inputs = demo_sequence(60.0).inputs
    return {
        mode: next(i for i in inputs if i.control == controls[0])
        for mode, controls in MODE_CONTROLS.items()
    }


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


def fitted_mode(card: ModelCard, mode: str, probe: Input) -> CardMode:
    """The ``mode`` of ``card``'s model as its simulated response to ``probe`` (on the
    card's pilot control, else on its surface: the model is linear, so the amplitude and a
    stick's gearing do not change the fit) shows it, fitted as the flown maneuvers are.

    A roll fit gives the real pole: its frequency is ``1 / tau`` and it has no damping ratio
    (``zeta`` 1, as ``card_mode``'s). A ModelError when the card takes no input of the mode.
    """
    model = card.model
    name = next((c for c in MODE_CONTROLS[mode] if c in model.inputs), None)
    if name is None:
        raise ModelError(
            f"card {card.testpoint!r} {card.axis}: no input {', '.join(MODE_CONTROLS[mode])}"
        )
    if model.dt_s is None:
        model = zoh(model, 1.0 / 40.0)
    dt = float(model.dt_s or 0.0)
    lead_s = MANEUVER_QUIET_S  # at rest before the input, as a flown maneuver window starts
    t = np.arange(0.0, lead_s + probe.duration_s + SETTLE_S, dt)
    drive = np.array([probe.ideal(probe.start_s + tk - lead_s) for tk in t])
    u = np.zeros((t.size, len(model.inputs)))
    u[:, model.input_index(name)] = drive
    y = simulate(model, u).outputs
    outputs = {o: y[:, k] for k, o in enumerate(model.outputs)}
    # the card's discrete model holds each sample of the probe (a zero-order hold): so the fit
    found = axis_modes(t, {name: drive, **outputs}, {"model": outputs}, axis=MODE_AXIS[mode],
                       hold="zoh")  # fmt: skip
    fit = found.modes["model"]
    if mode != "roll":
        return CardMode(fit.wn_radps, fit.zeta)
    if not fit.pole_radps:
        raise ModelError(f"card {card.testpoint!r}: the roll fit found no real pole")
    return CardMode(fit.pole_radps, 1.0, tau_s=1.0 / fit.pole_radps)


def fitted_modes(
    cards: Mapping[str, ModelCard], probes: Mapping[str, Input] | None = None
) -> dict[str, CardMode]:
    """``predicted_modes``'s modes, each as ``fitted_mode`` finds it (``script_probes`` by
    default)."""
    use = script_probes() if probes is None else probes
    return {
        mode: fitted_mode(cards[axis], mode, use[mode])
        for mode, (axis, _, _) in MODE_STATES.items()
        if axis in cards
    }
