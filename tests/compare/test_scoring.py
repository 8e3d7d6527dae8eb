"""Scores over spans of paired frames (compare/scoring.py) against closed forms: Theil's U
of exact, scaled, negated and offset predictions; the tolerance band at its boundary, in
value and in time; each maneuver judged against its own peak; the JSON document."""

import json
import math

import numpy as np
import pytest

from overplot.compare.detectors import Event
from overplot.compare.maneuver import Maneuver
from overplot.compare.scoring import in_maneuver, metrics_document, score
from overplot.compare.session import PairedFrame
from overplot.lti.card import Tolerance

DT_S = 0.025
T_S = np.arange(400) * DT_S  # 10 s: four whole periods of the 0.4 Hz sine
SINE = 2.0 * np.sin(2 * np.pi * 0.4 * T_S)


def paired(
    measured: np.ndarray,
    predicted: dict[str, np.ndarray],
    *,
    channel: str = "q_dps",
    maneuvers: np.ndarray | None = None,
) -> list[PairedFrame]:
    numbers = np.zeros(len(measured), dtype=int) if maneuvers is None else maneuvers
    return [
        PairedFrame(
            t_s=k * DT_S,
            maneuver=int(numbers[k]),
            flight={channel: float(measured[k])},
            predicted={source: {channel: float(v[k])} for source, v in predicted.items()},
            rates_dps={},
        )
        for k in range(len(measured))
    ]


def tic(measured: np.ndarray, predicted: np.ndarray, **tolerance: float) -> float:
    scores = score(
        paired(measured, {"linear": predicted}),
        channels=["q_dps"],
        sources=["linear"],
        tolerances={"q_dps": Tolerance(**tolerance)},
        dt_s=DT_S,
    )
    return scores["linear"]["q_dps"].tic


def test_theils_u_of_an_exact_prediction_is_zero() -> None:
    assert tic(SINE, SINE.copy()) == 0.0


@pytest.mark.parametrize("gain", [0.5, 2.0, 0.9])
def test_theils_u_of_a_scaled_prediction_is_its_closed_form(gain: float) -> None:
    # rms((1 - a) m) / (rms(m) + a rms(m)) = |1 - a| / (1 + a)
    assert tic(SINE, gain * SINE) == pytest.approx(abs(1 - gain) / (1 + gain), rel=1e-12)


@pytest.mark.parametrize("gain", [1.0, 0.3, 4.0])
def test_theils_u_of_a_negated_prediction_is_one(gain: float) -> None:
    assert tic(SINE, -gain * SINE) == pytest.approx(1.0, rel=1e-12)


def test_theils_u_of_an_offset_prediction_is_its_closed_form() -> None:
    # Whole periods: rms(m) = A / sqrt 2 and rms(m + c) = sqrt(A^2 / 2 + c^2).
    offset = 0.7
    expected = offset / (2.0 / math.sqrt(2) + math.sqrt(2.0**2 / 2 + offset**2))
    assert tic(SINE, SINE + offset) == pytest.approx(expected, rel=1e-9)


def within(residual: np.ndarray, *, hold_s: float, **tolerance: float) -> bool | None:
    # A ramp: excited (a flight at trim would have no tolerance check), and no noise.
    measured = 0.25 * np.arange(len(residual))  # exact in binary, as are the sums
    scores = score(
        paired(measured, {"linear": measured + residual}),
        channels=["q_dps"],
        sources=["linear"],
        tolerances={"q_dps": Tolerance(**tolerance)},
        dt_s=0.25,  # exact in binary: k frames are k / 4 s on the nose
        hold_s=hold_s,
    )
    return scores["linear"]["q_dps"].within_tolerance


def test_a_residual_on_the_band_is_inside_it() -> None:
    assert within(np.full(40, 0.5), hold_s=0.0, abs=0.5)
    assert not within(np.full(40, 0.5 + 1e-9), hold_s=0.0, abs=0.5)


@pytest.mark.parametrize(("frames_outside", "passes"), [(4, True), (5, False)])
def test_outside_the_band_as_long_as_the_hold_time_still_passes(
    frames_outside: int, passes: bool
) -> None:
    residual = np.full(40, 0.25)
    residual[10 : 10 + frames_outside] = 0.75  # outside for frames_outside * 0.25 s
    residual[30] = 0.75  # and once more, alone: runs do not add up
    assert within(residual, hold_s=1.0, abs=0.5) is passes


def test_each_maneuver_is_judged_against_its_own_peak() -> None:
    # 14 CFR 60: a relative tolerance applies to the parameter's maximum in the maneuver.
    measured = np.concatenate([10.0 * np.ones(40), np.ones(40)])
    numbers = np.repeat([1, 2], 40)
    frames = paired(measured, {"linear": measured + 0.5}, maneuvers=numbers)
    assert [p.t_s for p in in_maneuver(frames, 2)] == [p.t_s for p in frames[40:]]
    document = metrics_document(
        testpoint="TP",
        init_t=0.0,
        paired=frames,
        events=[],
        maneuvers=[Maneuver(1, 0.0, 1.0, "quiet"), Maneuver(2, 1.0, 2.0, "quiet")],
        channels=["q_dps"],
        sources=["linear"],
        tolerances={"q_dps": Tolerance(rel=0.1)},
        dt_s=DT_S,
    )
    first, second = (m["sources"]["linear"]["q_dps"] for m in document["maneuvers"])
    assert first["tolerance"] == pytest.approx(1.0) and first["within_tolerance"]
    assert second["tolerance"] == pytest.approx(0.1) and not second["within_tolerance"]
    whole = document["channels"]["q_dps"]
    assert whole["tolerance"] == pytest.approx(1.0) and whole["within_tolerance"]


def test_missing_values_are_left_out_and_an_unpredicted_channel_is_not_scored() -> None:
    measured = SINE.copy()
    measured[::10] = np.nan  # a tenth of the flight lost
    nonlinear = np.full(len(SINE), np.nan)  # this source predicts nothing of q
    scores = score(
        paired(measured, {"linear": SINE, "nonlinear": nonlinear}),
        channels=["q_dps", "alpha_deg"],  # alpha: in no frame at all
        sources=["linear", "nonlinear"],
        tolerances={},
        dt_s=DT_S,
    )
    assert scores == {"linear": {"q_dps": scores["linear"]["q_dps"]}, "nonlinear": {}}
    q = scores["linear"]["q_dps"]
    assert q.frames == 360 and q.tic == 0.0 and q.tolerance == math.inf and q.within_tolerance


def test_the_document_is_strict_json_with_the_linear_source_as_its_channels() -> None:
    frames = paired(SINE, {"nonlinear": SINE, "linear": 0.5 * SINE})
    event = Event("divergence", "q_dps", 1.0, None, "outside the band")
    document = metrics_document(
        testpoint="TP",
        init_t=None,
        paired=frames,
        events=[event],
        maneuvers=[Maneuver(1, 0.0, None, "end of data")],  # no frame carries its number
        channels=["q_dps"],
        sources=["nonlinear", "linear"],
        tolerances={},  # no band: infinite, written as null
        dt_s=DT_S,
    )
    again = json.loads(json.dumps(document, allow_nan=False))
    assert again["testpoint"] == "TP" and again["init_t"] is None and again["frames"] == 400
    assert again["channels"]["q_dps"]["tic"] == pytest.approx(0.5 / 1.5)  # the linear one
    assert again["channels"]["q_dps"]["tolerance"] is None
    assert again["sources"]["nonlinear"]["q_dps"]["tic"] == 0.0
    assert again["events"] == [
        {"kind": "divergence", "channel": "q_dps", "t_start": 1.0, "t_end": None,
         "detail": "outside the band"}
    ]  # fmt: skip
    (maneuver,) = again["maneuvers"]
    assert maneuver["number"] == 1 and maneuver["sources"] == {"nonlinear": {}, "linear": {}}


def test_without_a_linear_source_the_channels_are_the_first_sources() -> None:
    document = metrics_document(
        testpoint="TP",
        init_t=0.0,
        paired=paired(SINE, {"nonlinear": 2.0 * SINE}),
        events=[],
        maneuvers=[],
        channels=["q_dps"],
        sources=["nonlinear"],
        tolerances={},
        dt_s=DT_S,
    )
    assert document["channels"]["q_dps"]["tic"] == pytest.approx(1.0 / 3.0)
