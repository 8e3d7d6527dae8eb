"""A maneuver flown off its card's test point (issue 15: the demo's false ``N_p`` flag).

The demo flies x29-fig7 straight after x29-fig6, on one trim: in the phugoid that fig6's
pitch inputs leave, the aircraft accelerates from 600 to 612 ft/s and descends through the
maneuver (on average 1 % fast and 170 ft low: 2.6 % more dynamic pressure). Output error
holds the derivatives it does not estimate (the secondary control derivatives ``N_da``,
``L_dr``, ...) at its starting model's values; from the card's model at the card's condition
those are too small for the flight, and the free derivatives absorb the difference, the small
``N_p`` the most (-29 % flown noise-free, with the true card). Rebuilt at the condition flown
(``airframe.flown_condition``), the model holds what the aircraft has there.

The truth is the true airframe's linearization at the card's condition (the estimates are
given there, ``airframe.transfer_changes``). Flown noise-free, the estimates land within
``FLOWN_TOLERANCE`` of it: a little more than the 1 % of a maneuver flown from trim
(test_analysis_output_error_lateral), because the condition changes through the maneuver and
the model is the one of its mean condition.
"""

import numpy as np
import pytest

from overplot.aircraft.derivatives import derivative
from overplot.analysis.airframe import (
    AXES,
    FLOWN_CHANNELS,
    card_condition,
    card_model_errors,
    card_surface_model,
    flown_condition,
)
from overplot.analysis.estimate import Estimate
from overplot.analysis.identify import identify_card
from overplot.analysis.outliers import despike
from overplot.analysis.output_error import estimate
from overplot.analysis.records import Record, record_from_channels
from overplot.lti.card import ModelCard
from overplot.record.log import PREROLL_S
from overplot.sim.pilot import demo_sequence, script
from overplot.sim.run import Flight, fly

LATERAL = AXES["lateral"]
FIG6_S = script("x29-fig6").duration_s
FIG7_S = script("x29-fig7").duration_s
PULSE_S = min(i.start_s for i in script("x29-fig7").inputs)  # where the maneuver begins
FLOWN_TOLERANCE = 0.02
"""How far (a fraction of the value) the noise-free estimates may sit from the truth here."""
SEEDS = range(6)


def fig7_window(flight: Flight, start_s: float) -> tuple[Record, dict[str, np.ndarray]]:
    """The x29-fig7 maneuver that starts at ``start_s`` (with the recorder's pre-roll), as a
    record from the flight's trim (as a recording's initialize gives it), and the absolute
    speed and altitude over it."""
    t = np.array([t for t, _ in flight.frames])
    keep = (t >= start_s + PULSE_S - PREROLL_S) & (t < start_s + FIG7_S)
    channels = {c: np.array([v[c] for _, v in flight.frames])[keep] for c in flight.channels}
    trim = {**flight.truth["trim"]["outputs"], **flight.truth["trim"]["controls"]}
    record = record_from_channels(
        t[keep], channels, inputs=LATERAL.inputs, outputs=LATERAL.outputs, trim=trim
    )
    return record, {c: channels[c] for c in FLOWN_CHANNELS}


def after_fig6(*, seed: int, instrumented: bool) -> tuple[Record, dict[str, np.ndarray]]:
    """The demo's fig7: flown after fig6 without a new trim."""
    flight = fly(demo_sequence(FIG6_S + FIG7_S), seed=seed, instrumented=instrumented)
    return fig7_window(flight, FIG6_S)


def identified(card: ModelCard, record: Record, flown: dict[str, np.ndarray]) -> Estimate:
    return identify_card(card, [record], condition=flown_condition(card, flown)).estimate


@pytest.fixture(scope="module")
def clean() -> tuple[Record, dict[str, np.ndarray]]:
    return after_fig6(seed=0, instrumented=False)


@pytest.fixture(scope="module")
def truth(demo_cards_true: dict[str, ModelCard]) -> dict[str, float]:
    true = card_surface_model(demo_cards_true["lateral"])
    return {n: derivative(true, n) for n in LATERAL.params}


def test_the_demo_flies_fig7_off_its_test_point(
    clean: tuple[Record, dict[str, np.ndarray]], demo_cards: dict[str, ModelCard]
) -> None:
    card = demo_cards["lateral"]
    own, flown = card_condition(card), flown_condition(card, clean[1])
    assert own.vt_fps is not None and flown is not None and flown.vt_fps is not None
    assert flown.vt_fps > own.vt_fps + 3.0 and flown.alt_ft < own.alt_ft - 100.0
    assert np.ptp(clean[1]["vt_fps"]) > 10.0  # and accelerating through it


def test_at_the_card_condition_the_held_control_derivatives_move_n_p(
    clean: tuple[Record, dict[str, np.ndarray]], demo_cards_true: dict[str, ModelCard]
) -> None:
    """The cause, measured: the model at the card's condition flags the true N_p; freeing
    the aileron's yawing moment N_da (held otherwise) is enough to give it back."""
    record = despike(clean[0]).record
    model = card_surface_model(demo_cards_true["lateral"])
    held = estimate(model, LATERAL.params, [record], outputs=LATERAL.estimation_outputs)
    assert held.moved() == ("N_p",)
    freed = estimate(model, (*LATERAL.params, "N_da"), [record], outputs=LATERAL.estimation_outputs)
    assert freed.moved() == ()


def test_noise_free_the_true_card_moves_nothing(
    clean: tuple[Record, dict[str, np.ndarray]],
    demo_cards_true: dict[str, ModelCard],
    truth: dict[str, float],
) -> None:
    result = identified(demo_cards_true["lateral"], *clean)
    assert result.converged and result.moved() == ()
    assert any("flown at" in note for note in result.notes)  # the user is told
    for name, value in truth.items():
        assert result.values[name] == pytest.approx(value, rel=FLOWN_TOLERANCE), name


def test_noise_free_the_wrong_card_moves_exactly_its_deliberate_errors(
    clean: tuple[Record, dict[str, np.ndarray]],
    demo_cards: dict[str, ModelCard],
    truth: dict[str, float],
) -> None:
    card = demo_cards["lateral"]
    result = identified(card, *clean)
    assert set(result.moved()) == set(card_model_errors(card))
    for name, value in truth.items():  # the changes undo the errors: the card's condition
        assert result.values[name] == pytest.approx(value, rel=FLOWN_TOLERANCE), name


def test_noisy_repetitions_identify_n_p_as_when_flown_from_trim(
    demo_cards: dict[str, ModelCard],
) -> None:
    """Each repetition of the demo has its own noise (its own seed). Seed by seed, fig7 after
    fig6 against the same fig7 flown from trim: N_p's estimates agree on average, to three
    standard errors of the mean of the differences (with the card's condition they differ
    by 0.0065, fourteen of those standard errors), and the card's errors move every time."""
    card = demo_cards["lateral"]
    wrong = set(card_model_errors(card))
    differences = []
    for seed in SEEDS:
        off = identified(card, *after_fig6(seed=seed, instrumented=True))
        on = identified(card, *fig7_window(fly(script("x29-fig7"), seed=seed), 0.0))
        assert wrong <= set(off.moved()) and wrong <= set(on.moved())
        differences.append(off.values["N_p"] - on.values["N_p"])
    spread = float(np.std(differences, ddof=1)) / np.sqrt(len(differences))
    assert abs(float(np.mean(differences))) < 3.0 * spread
