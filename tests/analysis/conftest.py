"""Flights and models shared by the analysis tests (flown once per session: the simulator is
the slow part). The demo cards (``demo_cards``) come from the top-level conftest."""

from collections.abc import Callable

import pytest

from overplot.analysis.airframe import AXES, card_surface_model
from overplot.analysis.estimate import Estimate
from overplot.analysis.outliers import despike
from overplot.analysis.output_error import estimate
from overplot.analysis.records import Record, record_from_channels
from overplot.lti.card import ModelCard
from overplot.lti.statespace import StateSpace
from overplot.sim.pilot import Input, Script, script
from overplot.sim.run import Flight, fly

# A second lateral-directional maneuver, unlike x29-fig7: a 3-2-1-1 on the roll stick and a
# slower rudder doublet.
SECOND_LATERAL = Script(
    "lateral-3211",
    "roll-stick 3-2-1-1 and a slow pedal doublet",
    12.0,
    (Input("3211", "stick_roll_in", 1.5, 0.4, 0.3), Input("doublet", "pedal_in", 6.0, 0.6, 1.0)),
)

# Small pitch inputs: the elevator stays inside the F-16 table cell of its trim (0 to 12 deg;
# the trim is 1.45 deg at 600 ft/s and 10,000 ft), so the airframe is as linear as it gets.
SMALL_PITCH = Script(
    "pitch-small",
    "small pitch doublets (fast, slow) and a 3-2-1-1",
    12.0,
    (
        Input("doublet", "stick_pitch_in", 1.0, 0.3, 0.3),
        Input("doublet", "stick_pitch_in", 4.0, 0.3, 0.7),
        Input("3211", "stick_pitch_in", 7.5, 0.2, 0.3),
    ),
)


@pytest.fixture(scope="session")
def lateral_wrong(demo_cards: dict[str, ModelCard]) -> StateSpace:
    """The card's continuous lateral model: L_beta x0.5, N_beta x0.6, N_r x1.6."""
    return card_surface_model(demo_cards["lateral"])


@pytest.fixture(scope="session")
def lateral_true(demo_cards: dict[str, ModelCard]) -> StateSpace:
    """The linearization of the true demo airframe (what the simulator flies)."""
    return card_surface_model(demo_cards["lateral"], with_model_errors=False)


@pytest.fixture(scope="session")
def short_period_true(demo_cards: dict[str, ModelCard]) -> StateSpace:
    form = AXES["short_period"]
    return card_surface_model(
        demo_cards["longitudinal"], states=form.states, inputs=form.inputs, outputs=form.outputs
    )


@pytest.fixture(scope="session")
def fig7_noisy() -> Flight:
    return fly(script("x29-fig7"), aircraft="demo", seed=0, instrumented=True)


@pytest.fixture(scope="session")
def fig7_clean() -> Flight:
    return fly(script("x29-fig7"), aircraft="demo", seed=0, instrumented=False)


@pytest.fixture(scope="session")
def second_lateral_noisy() -> Flight:
    return fly(SECOND_LATERAL, aircraft="demo", seed=1, instrumented=True)


@pytest.fixture(scope="session")
def pitch_small_noisy() -> Flight:
    return fly(SMALL_PITCH, aircraft="demo", seed=0, instrumented=True)


@pytest.fixture(scope="session")
def pitch_small_clean() -> Flight:
    return fly(SMALL_PITCH, aircraft="demo", seed=0, instrumented=False)


def flight_record(flight: Flight, axis: str) -> Record:
    """A flight as a despiked record of an axis's inputs and outputs (trim: first 0.5 s)."""
    form = AXES[axis]
    t_s = [t for t, _ in flight.frames]
    channels = {c: [values[c] for _, values in flight.frames] for c in flight.channels}
    record = record_from_channels(
        t_s, channels, inputs=form.inputs, outputs=form.outputs, name=flight.truth["script"]
    )
    return despike(record).record


@pytest.fixture(scope="session")
def to_record() -> Callable[[Flight, str], Record]:
    return flight_record


@pytest.fixture(scope="session")
def fig7_identified(lateral_wrong: StateSpace, fig7_noisy: Flight) -> Estimate:
    """The lateral derivatives identified from the noisy x29-fig7 flight, from the wrong card."""
    form = AXES["lateral"]
    record = flight_record(fig7_noisy, "lateral")
    return estimate(lateral_wrong, form.params, [record], outputs=form.estimation_outputs)
