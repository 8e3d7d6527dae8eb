"""A maneuver flown off its card's test point (issue 15: the demo's false ``N_p`` flag).

The demo flies x29-fig7 straight after x29-fig6, on one trim: in the phugoid that fig6's
pitch inputs leave, the aircraft accelerates from 600 to 612 ft/s and descends through the
maneuver (on average 1 % fast and 170 ft low: 2.6 % more dynamic pressure). Output error
holds the derivatives it does not estimate (the secondary control derivatives ``N_da``,
``L_dr``, ...) at its starting model's values; from the card's model at the card's condition
those are too small for the flight, and the free derivatives absorb the difference, the small
``N_p`` the most (-29 % flown noise-free, with the true card). Rebuilt at the condition flown
(``airframe.flown_condition``), the model holds what the aircraft has there.

Measured on the demo (issue 15): with N_da and L_dr held, N_p moved from -0.0199 to -0.0128
on the recording ``make demo`` leaves; with them estimated, N_da moved instead (+5 %). The
rest of the false flags on one noisy fig7 (N_p, L_r, in a third of the seeds, flown from trim
as well) is not this: the surfaces' measurement noise, which output error takes as exact,
scatters N_p about twice its bound (measured with the surface noise alone).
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
SEEDS = range(8)
CONTROLS = ("L_da", "N_dr", "L_dr", "N_da")
"""The control powers: what a dynamic pressure other than the card's scales first."""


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
def truth_controls(demo_cards_true: dict[str, ModelCard]) -> dict[str, float]:
    true = card_surface_model(demo_cards_true["lateral"])
    return {n: derivative(true, n) for n in CONTROLS}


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


def test_noise_free_the_control_powers_come_nearer_the_truth(
    clean: tuple[Record, dict[str, np.ndarray]],
    demo_cards_true: dict[str, ModelCard],
    truth_controls: dict[str, float],
) -> None:
    """Dynamic pressure acts on every control power alike: at the card's condition each
    comes out 2 to 4 % large (the flight's 2.6 % more dynamic pressure), at the condition
    flown nearer the truth, every one."""
    card = demo_cards_true["lateral"]
    at_card = identify_card(card, [clean[0]]).estimate
    at_flown = identified(card, *clean)
    assert any("flown at" in note for note in at_flown.notes)  # the user is told
    for name, value in truth_controls.items():
        assert abs(at_flown.values[name] - value) < abs(at_card.values[name] - value), name


def test_noisy_repetitions_move_the_card_errors_and_no_control_power(
    demo_cards: dict[str, ModelCard],
) -> None:
    """Each repetition of the demo has its own noise (its own seed). Seed by seed, fig7 after
    fig6, from the wrong card: the card's errors move every time, and no control power ever
    does (at the card's condition ``N_da`` moved in five of these eight)."""
    card = demo_cards["lateral"]
    wrong = set(card_model_errors(card))
    for seed in SEEDS:
        off = identified(card, *after_fig6(seed=seed, instrumented=True))
        assert wrong <= set(off.moved()) and not set(off.moved()) & set(CONTROLS), seed
