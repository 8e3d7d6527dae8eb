"""One call for ``overplot identify``: a card, its maneuver records, and what they say.

Picks the identification model of the card's axis (``airframe.AXES``: the lateral-directional
model of a lateral card, the short period of a longitudinal one), rebuilds its continuous
model from the card, excludes spikes, estimates the derivatives by output error and, for a
surface-driven card, builds the updated card.

Output error starts from the card. When it does not converge from there (a card far from the
aircraft flown: another aircraft's, a wrong sign), it starts again from equation-error
estimates (``equation_error``: regression of the measured states' derivatives; SIDPAC's
order), and the estimate says so (``Estimate.start``, ``start_reason``, a note).

Given the condition the maneuvers were flown at (``airframe.flown_condition``), the estimation
starts from the card's model rebuilt there, so that the derivatives it holds are the
aircraft's at that condition, and the estimates are carried back to the card's condition
(``airframe.transfer_changes``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

from overplot.aircraft.model import FlightCondition
from overplot.analysis.airframe import (
    AXES,
    AxisForm,
    card_condition,
    card_surface_model,
    transfer_changes,
)
from overplot.analysis.card_update import updated_card, updated_model
from overplot.analysis.equation_error import equation_error
from overplot.analysis.estimate import Estimate
from overplot.analysis.outliers import despike
from overplot.analysis.output_error import estimate
from overplot.analysis.records import Record
from overplot.errors import ModelError
from overplot.lti.card import ModelCard
from overplot.lti.statespace import StateSpace

CARD_AXES = {"lateral": "lateral", "longitudinal": "short_period"}
"""The identification model used for each card axis."""


@dataclass(frozen=True)
class Identification:
    """What ``identify_card`` found.

    ``initial`` is the continuous model the estimation started from (the card's), ``model``
    the one with the estimates; ``card`` the updated card, or None for a stick-driven card
    (whose update belongs to the model bank: the airframe must be augmented again);
    ``spikes`` the excluded samples per record (channel -> times, s).
    """

    form: AxisForm
    estimate: Estimate
    initial: StateSpace
    model: StateSpace
    card: ModelCard | None
    spikes: list[dict[str, list[float]]]


def identify_card(
    card: ModelCard,
    records: Sequence[Record],
    *,
    params: Sequence[str] | None = None,
    initial_state: str = "zero",
    max_iter: int = 50,
    condition: FlightCondition | None = None,
) -> Identification:
    """Identify the derivatives of a card's axis from maneuver records.

    Parameters
    ----------
    card
        The test point's card for the axis flown.
    records
        The maneuvers (perturbations from trim) with the axis's surfaces and outputs.
    params
        Derivative names; by default the axis's (``AXES[...].params``) and its secondary
        ones (``secondary``), which are held at the card's values, and the rest estimated
        again, when these records do not determine them (poorly determined or unresolved).
    initial_state, max_iter
        As ``output_error.estimate``.
    condition
        Where the records were flown (``airframe.flown_condition``), when known; None: at the
        card's condition.
    """
    form = AXES[CARD_AXES[card.axis]]

    def model_at(at: FlightCondition | None) -> StateSpace:
        if card.drive == "surfaces":
            return card_surface_model(card, condition=at)
        return card_surface_model(
            card, states=form.states, inputs=form.inputs, outputs=form.outputs, condition=at
        )

    initial = model_at(None)
    flown = initial if condition is None else model_at(condition)
    cleaned = [despike(r) for r in records]
    despiked = [c.record for c in cleaned]
    if params is not None:
        result = _fit(flown, form, list(params), despiked, initial_state, max_iter)
    else:
        names = [*form.params, *form.secondary]
        result = _fit(flown, form, names, despiked, initial_state, max_iter)
        undetermined = [n for n in form.secondary if not result.determined(n)]
        if undetermined:  # held at the card's values and the rest estimated again
            kept = [n for n in names if n not in undetermined]
            result = _fit(flown, form, kept, despiked, initial_state, max_iter)
            note = (
                f"held at the card's model's values, not determined by these maneuvers: "
                f"{undetermined}"
            )
            result = replace(result, notes=(*result.notes, note))
    if condition is not None:
        own = card_condition(card)
        result = transfer_changes(
            result,
            initial,
            f"flown at {condition.vt_fps:.1f} ft/s and {condition.alt_ft:,.0f} ft (the card: "
            f"{own.vt_fps:g} ft/s, {own.alt_ft:,.0f} ft): the derivatives held are the "
            "aircraft's there; the estimates are carried to the card's condition in proportion",
        )
    return Identification(
        form=form,
        estimate=result,
        initial=initial,
        model=updated_model(initial, result),
        card=updated_card(card, initial, result) if card.drive == "surfaces" else None,
        spikes=[c.spikes for c in cleaned],
    )


def _fit(
    initial: StateSpace,
    form: AxisForm,
    names: Sequence[str],
    records: Sequence[Record],
    initial_state: str,
    max_iter: int,
) -> Estimate:
    """Output error from the card, and again from equation error if that did not converge."""

    def fit(start: dict[str, float] | None = None) -> Estimate:
        return estimate(
            initial,
            names,
            records,
            outputs=form.estimation_outputs,
            initial_state=initial_state,
            max_iter=max_iter,
            start=start,
        )

    result = fit()
    if result.converged:
        return result
    reason = f"output error from the card did not converge in {result.iterations} iterations"
    try:
        start = equation_error(initial, names, records)
    except ModelError as exc:
        return replace(result, notes=(*result.notes, f"no equation-error start: {exc}"))
    again = fit(start)
    note = f"started from equation-error estimates: {reason}"
    return replace(again, start="equation error", start_reason=reason, notes=(*again.notes, note))
