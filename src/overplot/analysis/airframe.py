"""The continuous surface-driven airframe model of a test point and axis.

Identification moves entries of the continuous model (derivatives are its ``A`` and ``B``),
but a model card keeps only the discrete one. Recovering ``A`` from ``e^{A T}`` by a matrix
logarithm is fragile (branches, near-defective modes), so the continuous model is rebuilt the
way the model bank built it: trim the aircraft at the card's flight condition, linearize about
the trim, keep the axis's states, inputs and outputs, and scale the card's deliberate model
errors. For a surface-driven card the rebuilt model is checked against the card: its
zero-order hold must reproduce the card's discrete matrices.

The axis's names are parameters (a card's own, by default); ``AXES`` gives the forms that
identification uses when asked for an axis by name.

A maneuver is rarely flown exactly at its card's condition (the demo flies x29-fig7 in the
phugoid that x29-fig6's pitch inputs leave: 1 % fast and 170 ft low on average). Output error
holds every derivative it does not estimate at the starting model's value, so a model at the
card's condition holds the secondary control derivatives at the card's dynamic pressure; the
free ones then absorb the difference, and the small ones the most (the demo's ``N_p`` moved
by 35 %, twice its 2-sigma bound, for a 2.6 % difference in dynamic pressure; with those
estimated, ``N_da`` moved instead, by 5 %). Hence
``card_surface_model(card, condition=flown_condition(card, samples))``: the card's model, its
deliberate errors and identified derivatives included, rebuilt at the condition flown, and
``transfer_changes`` to give the estimates' changes at the card's own condition.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike

from overplot.aircraft.derivatives import derivative, resolve, scale_derivatives
from overplot.aircraft.linearize import LATERAL_INPUTS, LATERAL_STATES
from overplot.aircraft.model import FlightCondition
from overplot.aircraft.registry import linearize_aircraft, make_aircraft, trim_aircraft
from overplot.analysis.card_update import identified_derivatives
from overplot.analysis.estimate import Estimate
from overplot.analysis.parameters import set_derivatives
from overplot.errors import ModelError
from overplot.lti.card import ModelCard
from overplot.lti.discretize import zoh
from overplot.lti.statespace import StateSpace

CARD_MATCH_RTOL = 1e-9
"""How closely the rebuilt model's zero-order hold must reproduce a card's matrices."""
FLOWN_CHANNELS = ("vt_fps", "alt_ft")
"""The measured channels that say where a maneuver was flown (``flown_condition``)."""


@dataclass(frozen=True)
class AxisForm:
    """An identification model: its states, inputs and outputs, the outputs the output error
    is taken over, and the derivatives estimated by default."""

    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    estimation_outputs: tuple[str, ...]
    params: tuple[str, ...]
    secondary: tuple[str, ...] = ()
    """Estimated by default too, but held at the card's values when the maneuvers do not
    determine them (``identify.identify_card``)."""
    controls: tuple[str, ...] = ()
    """The pilot's controls of the axis, whose inputs mark its maneuvers in a flight file."""


AXES: dict[str, AxisForm] = {
    # Dutch roll, roll and spiral modes. The output error is taken over beta, p and r only:
    # phi is the integral of p, so the noise of the measured aileron (which output error takes
    # as exact) integrates into a random walk in the simulated phi that biased N_r and
    # Y_beta of the demo by 12 and 16 %; ny_g's row holds side-force terms that would have to
    # move with Y_beta. Default parameters: the stiffness, damping and cross derivatives and
    # the primary control powers; the kinematic Y_p, Y_r and the secondary control
    # derivatives (Y_da, Y_dr, L_dr, N_da), whose identifiability depends on the maneuver,
    # are held unless asked for (docs/identification.md).
    "lateral": AxisForm(
        states=LATERAL_STATES,
        inputs=LATERAL_INPUTS,
        outputs=("beta_deg", "p_dps", "r_dps", "phi_deg", "ny_g"),
        estimation_outputs=("beta_deg", "p_dps", "r_dps"),
        params=("Y_beta", "L_beta", "L_p", "L_r", "N_beta", "N_p", "N_r", "L_da", "N_dr"),
        # The cross control powers: held at a card of another aircraft (the F-16's L_dr is
        # ten times a transport's), they bend every other estimate; separate aileron and
        # rudder inputs determine them, a maneuver whose loops move both surfaces may not.
        secondary=("L_dr", "N_da"),
        controls=("stick_roll_in", "pedal_in"),
    ),
    # The short period alone: speed and pitch attitude held at trim. Z_q (nearly 1: the
    # kinematics of alpha) and Z_de (tiny) are held.
    "short_period": AxisForm(
        states=("alpha_rad", "q_radps"),
        inputs=("elevator_deg",),
        outputs=("alpha_deg", "q_dps"),
        estimation_outputs=("alpha_deg", "q_dps"),
        params=("Z_alpha", "M_alpha", "M_q", "M_de"),
        controls=("stick_pitch_in",),
    ),
}


def surface_driven_model(
    aircraft: str,
    condition: FlightCondition,
    *,
    states: Sequence[str],
    inputs: Sequence[str],
    outputs: Sequence[str],
    model_errors: Mapping[str, float] | None = None,
) -> StateSpace:
    """The continuous bare-airframe model of an aircraft at a flight condition.

    Parameters
    ----------
    aircraft
        A name of ``overplot.aircraft.registry`` (``"f16"``, ``"demo"``, ``"jsbsim:NAME"``).
    condition
        The trim condition (``xcg`` and ``weight_lb`` configure the aircraft).
    states, inputs, outputs
        The axis's names, in order (e.g. ``AXES["lateral"]``).
    model_errors
        Scale factors on named derivatives (a card's deliberate errors); those whose equation
        is not among ``states`` are ignored, as the model bank ignores them.

    Returns
    -------
    StateSpace
        Continuous time; ``A``, ``B`` in the states' units per second per unit of state or
        input, ``C``, ``D`` in the output channels' units.
    """
    model = make_aircraft(aircraft, xcg=condition.xcg, weight_lb=condition.weight_lb)
    trim_point = trim_aircraft(model, condition)
    full = linearize_aircraft(model, trim_point)
    reduced = full.reduce_states(states).select(inputs=inputs, outputs=outputs)
    errors = {k: v for k, v in (model_errors or {}).items() if resolve(k)[0] in states}
    return scale_derivatives(reduced, errors)


def card_condition(card: ModelCard) -> FlightCondition:
    """The level-flight condition a card was built at (a card does not record turns)."""
    condition = card.condition
    if "vt_fps" not in condition or "alt_ft" not in condition:
        raise ModelError(
            f"card {card.testpoint!r}: its condition needs vt_fps and alt_ft, got "
            f"{sorted(condition)}"
        )
    return FlightCondition(
        alt_ft=condition["alt_ft"],
        vt_fps=condition["vt_fps"],
        xcg=condition.get("xcg"),
        weight_lb=condition.get("weight_lb"),
    )


def card_model_errors(card: ModelCard) -> dict[str, float]:
    """The deliberate model errors a card was built with (its provenance)."""
    raw = card.provenance.get("model_errors", "{}")
    try:
        errors = json.loads(raw)
    except json.JSONDecodeError:
        raise ModelError(f"card {card.testpoint!r}: provenance.model_errors is not JSON") from None
    if not isinstance(errors, dict):
        raise ModelError(f"card {card.testpoint!r}: provenance.model_errors is not an object")
    return {str(k): float(v) for k, v in errors.items()}


def card_surface_model(
    card: ModelCard,
    *,
    states: Sequence[str] | None = None,
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
    with_model_errors: bool = True,
    condition: FlightCondition | None = None,
) -> StateSpace:
    """The continuous surface-driven model of a card's test point and axis.

    For a surface-driven card the names default to the card's own and the result is checked
    against the card (its zero-order hold at ``card.dt_s`` must give the card's matrices, to
    ``CARD_MATCH_RTOL``). A stick-driven card holds the airframe augmented with its
    flight-control system, so the airframe's names must be given (e.g.
    ``AXES["short_period"]``) and there is nothing to check against.

    A card updated by identification (``card_update.updated_card``) gets its identified
    derivatives set after the deliberate errors, as it was built. ``with_model_errors=False``
    gives the model with neither: the linearization of the aircraft itself.

    ``condition`` (``flown_condition``): the model at another flight condition, the one a
    maneuver was flown at. The aircraft is linearized there and the card's deliberate errors
    scale it as they scale the card; an identified derivative keeps its ratio to the
    card's condition's value (``carried``). There is no card to check it against.
    """
    aircraft = card.provenance.get("aircraft")
    if not aircraft:
        raise ModelError(f"card {card.testpoint!r}: provenance names no aircraft")
    surface_card = card.drive == "surfaces"
    if not surface_card and (states is None or inputs is None or outputs is None):
        raise ModelError(
            f"card {card.testpoint!r} ({card.axis}) is stick-driven: give the airframe's "
            "states, inputs and outputs (e.g. AXES['short_period'])"
        )
    names = card.model

    def linearized(at: FlightCondition) -> StateSpace:
        return surface_driven_model(
            aircraft,
            at,
            states=names.states if states is None else states,
            inputs=names.inputs if inputs is None else inputs,
            outputs=names.outputs if outputs is None else outputs,
            model_errors=card_model_errors(card) if with_model_errors else None,
        )

    own = card_condition(card)
    model = linearized(own if condition is None else condition)
    identified = identified_derivatives(card) if with_model_errors else {}
    if identified and condition is not None:
        # What was identified at the card's condition, carried to the one flown.
        unidentified = linearized(own)
        identified = {
            n: carried(v, derivative(unidentified, n), derivative(model, n))
            for n, v in identified.items()
        }
    if identified:
        model = set_derivatives(model, identified)
    if condition is not None:
        return model
    same_names = (model.states, model.inputs, model.outputs) == (
        names.states,
        names.inputs,
        names.outputs,
    )
    if surface_card and same_names and with_model_errors:
        _check_against_card(card, model)
    return model


def flown_condition(card: ModelCard, samples: Mapping[str, ArrayLike]) -> FlightCondition | None:
    """The condition a card's maneuvers were flown at: the card's, with the mean of the
    measured speed and altitude over the maneuvers (``samples["vt_fps"]``, ``["alt_ft"]``,
    absolute, in those units). None when either is missing or has no finite sample (flight
    data without them is taken as flown at the card's condition).
    """
    means = {}
    for channel in FLOWN_CHANNELS:
        if channel not in samples:
            return None
        values = np.asarray(samples[channel], dtype=np.float64).reshape(-1)
        finite = values[np.isfinite(values)]
        if finite.size == 0:
            return None
        means[channel] = float(np.mean(finite))
    return replace(card_condition(card), vt_fps=means["vt_fps"], alt_ft=means["alt_ft"])


def carried(value: float, source: float, target: float) -> float:
    """A derivative's ``value`` relative to a model's ``source`` value, carried to another
    model whose value is ``target``: in proportion (dimensional derivatives scale with the
    dynamic pressure, so the ratio to the model is what a condition does not change), or,
    where the source is zero, as a difference."""
    if source == 0.0:
        return target + value - source
    return value * target / source


def transfer_changes(estimate: Estimate, model: StateSpace, note: str | None = None) -> Estimate:
    """An estimate made from one model, carried onto another's values of the same
    derivatives (``carried``): ``initial`` becomes ``model``'s, ``values``, ``std`` and
    ``cramer_rao`` scale with it (so ``moved`` judges alike). For an estimate made at the
    condition flown, given at the card's condition: what the card has wrong. Correlations
    and the rest are the estimate's own; ``note`` is added to its notes.
    """
    names = estimate.names
    initial = {n: derivative(model, n) for n in names}
    values = {n: carried(estimate.values[n], estimate.initial[n], initial[n]) for n in names}
    scale = {
        n: abs(initial[n] / estimate.initial[n]) if estimate.initial[n] != 0.0 else 1.0
        for n in names
    }
    return replace(
        estimate,
        values=values,
        initial=initial,
        std={n: estimate.std[n] * scale[n] for n in names},
        cramer_rao={n: estimate.cramer_rao[n] * scale[n] for n in names},
        notes=estimate.notes if note is None else (*estimate.notes, note),
    )


def _check_against_card(card: ModelCard, model: StateSpace) -> None:
    rebuilt = zoh(model, card.dt_s)
    pairs = zip("ABCD", (rebuilt.A, rebuilt.B, rebuilt.C, rebuilt.D),
                (card.model.A, card.model.B, card.model.C, card.model.D), strict=True)  # fmt: skip
    for label, ours, theirs in pairs:
        scale = max(1.0, float(np.max(np.abs(theirs)))) if theirs.size else 1.0
        error = float(np.max(np.abs(ours - theirs))) if theirs.size else 0.0
        if error > CARD_MATCH_RTOL * scale:
            raise ModelError(
                f"card {card.testpoint!r} ({card.axis}): the rebuilt model's {label} differs "
                f"from the card's by {error:.3g}; the card was built from another aircraft "
                "model or version"
            )
