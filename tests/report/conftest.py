"""A hand-built maneuver for the hard-copy tests: a pitch pulse whose response is a known
second-order mode, with its model card, scores and events made up here, not flown."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
from scipy import signal

from overplot.compare.metrics import AGREES, DISAGREES, NOT_EXCITED
from overplot.lti.card import ModelCard, SurfaceLimits, Tolerance
from overplot.lti.statespace import StateSpace
from overplot.record import EventEntry, Score
from overplot.report import ManeuverRecord

WN_RADPS = 3.0
ZETA = 0.4
DT_S = 0.025
LIMITS = {
    "elevator_deg": SurfaceLimits(min=-25.0, max=25.0, rate_dps=60.0),
    "aileron_deg": SurfaceLimits(min=-21.5, max=21.5, rate_dps=80.0),
    "rudder_deg": SurfaceLimits(min=-30.0, max=30.0, rate_dps=120.0),
}


def make_card(axis: str = "longitudinal") -> ModelCard:
    rng = np.random.default_rng(7)
    model = StateSpace(
        rng.normal(size=(2, 2)) / 3, rng.normal(size=(2, 1)), np.eye(2), np.zeros((2, 1)),
        states=["alpha_deg", "q_dps"], inputs=["elevator_deg"],
        outputs=["alpha_deg", "q_dps"], dt_s=DT_S,
    )  # fmt: skip
    return ModelCard(
        testpoint="TP-REPORT",
        condition={"vt_fps": 600.0, "alt_ft": 10000.0},
        axis=axis,
        drive="surfaces",
        model=model,
        trim={"elevator_deg": -1.5, "alpha_deg": 2.0, "q_dps": 0.0},
        limits=dict(LIMITS),
        tolerances={"q_dps": Tolerance(abs=0.5)},
        provenance={"aircraft": "testplane", "method": "made up for the test"},
    )


def make_score(tic: float, *, within: bool | None, tolerance: float = 0.5) -> Score:
    """A made-up score; ``within`` None is a channel not excited (no U, no check)."""
    verdict = {None: NOT_EXCITED, True: AGREES, False: DISAGREES}[within]
    return Score(
        tic=tic, bias_proportion=0.1, variance_proportion=0.2, covariance_proportion=0.7,
        rms=0.25, max_abs=0.75, tolerance=tolerance, longest_outside_s=0.0,
        within_tolerance=within, lag_s=0.0, frames=200, noise_rms=0.02,
        excited=within is not None, verdict=verdict, spikes_excluded=0,
    )  # fmt: skip


def pitch_pulse(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """An elevator pulse (deg) and the pitch rate (deg/s) of a mode of ``WN_RADPS``,
    ``ZETA`` it excites: ``q'' + 2 zeta wn q' + wn^2 q = -wn^2 elevator``."""
    elevator = np.where((t >= 1.0) & (t < 1.5), 4.0, 0.0)
    mode = signal.lti([-(WN_RADPS**2)], [1.0, 2 * ZETA * WN_RADPS, WN_RADPS**2])
    _, q, _ = signal.lsim(mode, elevator, t)
    return elevator, q


@pytest.fixture
def record() -> ManeuverRecord:
    t = np.arange(0.0, 8.0, DT_S)
    elevator, q = pitch_pulse(t)
    nz = 0.02 * q
    channels = ["q_dps", "nz_g", "alpha_deg", "theta_deg", "beta_deg"]
    flight = {
        "q_dps": q,
        "nz_g": nz,
        "alpha_deg": 0.1 * q,
        "theta_deg": np.cumsum(q) * DT_S,
        "beta_deg": np.zeros_like(t),
        "elevator_deg": elevator,
    }
    return ManeuverRecord(
        aircraft="testplane",
        testpoint="TP-REPORT",
        number=7,
        t_start=1.0,
        t_end=8.0 - DT_S,
        halted_by="quiet",
        t=t,
        flight=flight,
        predicted={
            "linear": {c: 1.3 * flight[c] for c in channels},
            "nonlinear": {c: flight[c] for c in channels},
        },
        rates={"elevator_deg": np.gradient(elevator, DT_S)},
        rate_delay_s=0.05,
        events=[
            EventEntry("rate_saturation", "elevator_deg", 1.0, 1.1, "rate limit 60 deg/s"),
            EventEntry("divergence", "q_dps", 1.2, None, "linear outside its band"),
        ],
        metrics={
            "linear": {
                "q_dps": make_score(0.21, within=False),
                "nz_g": make_score(0.05, within=True),
                "beta_deg": make_score(math.nan, within=None),
            },
            "nonlinear": {
                "q_dps": make_score(0.01, within=True),
                "nz_g": make_score(0.0, within=True),
            },
        },
        trim={"elevator_deg": -1.5, "alpha_deg": 2.0},
        cards={"longitudinal": make_card()},
    )


@pytest.fixture
def card() -> ModelCard:
    return make_card()


@pytest.fixture
def score() -> Callable[..., Score]:
    """Scores made up for the test: ``score(tic, within=...)``."""
    return make_score


@pytest.fixture
def pitch_mode() -> tuple[float, float]:
    """The natural frequency (rad/s) and damping of the record's pitch response."""
    return WN_RADPS, ZETA
