"""The comparison session driven by the simulator's truth."""

import numpy as np
import pytest

from overplot.channels import Schema
from overplot.compare.maneuver import ManeuverState
from overplot.compare.replay import replay
from overplot.compare.session import ComparisonSession
from overplot.lti.card import ModelCard
from overplot.sim.pilot import script
from overplot.sim.run import Flight, fly
from overplot.telemetry.frame import Frame


@pytest.fixture(scope="module")
def right(demo_cards_true: dict[str, ModelCard]) -> dict[str, ModelCard]:
    """DEMO-TP1's models of the airframe the simulator flies."""
    return demo_cards_true


@pytest.fixture(scope="module")
def wrong(demo_cards: dict[str, ModelCard]) -> dict[str, ModelCard]:
    """DEMO-TP1's cards as the card file has them: L_beta x0.5, N_beta x0.6, N_r x1.6."""
    return demo_cards


@pytest.fixture(scope="module")
def fig6() -> Flight:
    return fly(script("x29-fig6"), seed=11)


@pytest.fixture(scope="module")
def fig7() -> Flight:
    return fly(script("x29-fig7"), seed=12)


def frames_of(flight: Flight) -> list[Frame]:
    schema = Schema.of(flight.channels)
    return [Frame(t, schema, np.array([v[c] for c in schema.names])) for t, v in flight.frames]


def merged(spans: list[dict], gap_s: float) -> list[list[float]]:
    out: list[list[float]] = []
    for s in sorted(spans, key=lambda s: s["t_start"]):
        if out and s["t_start"] - out[-1][1] <= gap_s:
            out[-1][1] = max(out[-1][1], s["t_end"])
        else:
            out.append([s["t_start"], s["t_end"]])
    return out


def test_fig6_rate_saturation_is_detected_where_the_truth_has_it(fig6: Flight, right) -> None:
    run = replay(frames_of(fig6), right)
    detected = [e for e in run.session.events if e.kind == "rate_saturation"]
    truth = merged([s for s in fig6.truth["limits"] if s["kind"] == "rate"], gap_s=0.05)
    assert detected, "no rate saturation detected at the rap"
    for event in detected:  # nothing else is called rate saturation
        assert event.channel == "elevator_deg"
        assert any(t0 - 0.1 <= event.t_start and event.t_end <= t1 + 0.1 for t0, t1 in truth)
    longest = max(truth, key=lambda s: s[1] - s[0])
    assert any(
        abs(e.t_start - longest[0]) <= 0.1 and abs(e.t_end - longest[1]) <= 0.1 for e in detected
    )
    # The doublets agree; the rap, where the linear model knows no rate limit, does not.
    doublets, rap = run.metrics["maneuvers"][:2]
    assert doublets["t_start"] == pytest.approx(5.0) and rap["t_start"] == pytest.approx(18.0)
    for channel in ("alpha_deg", "q_dps", "nz_g"):
        assert doublets["sources"]["linear"][channel]["within_tolerance"]
        assert doublets["sources"]["linear"][channel]["tic"] < 0.05
    assert not rap["sources"]["linear"]["q_dps"]["within_tolerance"]


def test_fig7_wrong_derivatives_fail_tolerance_and_the_right_model_passes(
    fig7: Flight, right, wrong
) -> None:
    frames = frames_of(fig7)
    bad = replay(frames, wrong).metrics["channels"]
    good = replay(frames, right).metrics["channels"]
    for channel in ("beta_deg", "p_dps", "r_dps"):
        assert not bad[channel]["within_tolerance"], channel
        assert good[channel]["within_tolerance"], channel
        # (The right model's sideslip U is raised by the vane's spikes, not by the model.)
        assert good[channel]["tic"] < bad[channel]["tic"] / 2


def paired_predictions(session: ComparisonSession, frames: list[Frame], init_at: float):
    out = []
    for frame in frames:
        out += session.process(frame)
        if abs(frame.t_s - init_at) < 1e-9:
            session.initialize()
    return {round(p.t_s, 6): p.predicted["linear"] for p in out}


def test_duplicated_reordered_and_dropped_frames_do_not_corrupt_the_models(
    fig6: Flight, right
) -> None:
    clean = frames_of(fig6)
    noisy: list[Frame] = []
    late: set[int] = set()
    for k, frame in enumerate(clean):
        if k % 50 == 7:
            noisy += [frame, frame]  # duplicated
        elif k % 50 == 20 and k + 1 < len(clean):
            noisy += [clean[k + 1], frame]  # reordered: k arrives after k + 1
            late.add(k)
        elif k % 50 == 21:
            continue  # already sent
        else:
            noisy.append(frame)
    session = ComparisonSession(right)
    got = paired_predictions(session, noisy, 1.0)
    assert session.counters.rejected["duplicate"] == sum(
        1 for k in range(len(clean)) if k % 50 == 7
    )
    assert session.counters.rejected["out_of_order"] == len(late)
    # A refused frame leaves no trace: the same as a clean stream that never had it.
    without_late = [f for k, f in enumerate(clean) if k not in late]
    assert got == paired_predictions(ComparisonSession(right), without_late, 1.0)
    # Every model tick is still paired, once; the gaps are bridged and flagged.
    clean_ticks = paired_predictions(ComparisonSession(right), clean, 1.0)
    assert set(got) == set(clean_ticks)
    dropouts = [e for e in session.events if e.kind == "dropout"]
    assert len(dropouts) == sum(1 for k in late if clean[k].t_s > 1.0)


def test_initializing_twice_equals_initializing_once_at_the_second_time(
    fig6: Flight, right
) -> None:
    frames = frames_of(fig6)
    twice = ComparisonSession(right)
    once = ComparisonSession(right)
    out_twice, out_once = [], []
    for frame in frames:
        out_twice += twice.process(frame)
        out_once += once.process(frame)
        if abs(frame.t_s - 1.0) < 1e-9:
            twice.initialize()
        if abs(frame.t_s - 3.0) < 1e-9:
            twice.initialize()
            once.initialize()
            out_twice, out_once = [], []  # what each shows from the second initialize on
    assert len(out_once) > 100
    as_seen = lambda ps: [(p.t_s, p.flight, p.predicted, p.maneuver) for p in ps]  # noqa: E731
    assert as_seen(out_twice) == as_seen(out_once)
    assert twice.trim == once.trim


def test_a_long_dropout_loses_the_session_until_initialized_again(fig6: Flight, right) -> None:
    frames = frames_of(fig6)
    session = ComparisonSession(right, lost_after_s=1.0)
    for frame in frames[:80]:
        session.process(frame)
    session.initialize()
    assert session.process(frames[200]) == []  # 3 s later
    assert session.maneuvers.state is ManeuverState.LOST
    assert session.process(frames[201]) == []
    session.initialize()
    assert [p.t_s for p in session.process(frames[202])] == pytest.approx(
        [frames[201].t_s, frames[202].t_s]
    )


def test_telemetry_at_another_rate_is_resampled_to_the_model_ticks(fig6: Flight, right) -> None:
    frames = frames_of(fig6)
    session = ComparisonSession(right)
    ticks = []
    for frame in frames[::2]:  # 20 Hz telemetry
        ticks += [p.t_s for p in session.process(frame)]
        if abs(frame.t_s - 1.0) < 1e-9:
            session.initialize()
    assert np.allclose(np.diff(ticks), 0.025)  # the models still step at their 40 Hz


def test_the_nonlinear_prediction_follows_the_flight_through_the_rap(fig6: Flight, right) -> None:
    rap = replay(frames_of(fig6), right).metrics["maneuvers"][1]
    assert rap["t_start"] == pytest.approx(18.0)
    for channel in ("q_dps", "nz_g", "alpha_deg"):
        linear = rap["sources"]["linear"][channel]
        nonlinear = rap["sources"]["nonlinear"][channel]
        assert nonlinear["tic"] < 0.05 < 0.1 < linear["tic"], channel
        assert nonlinear["within_tolerance"]
