"""Every way a maneuver ends reaches the log, the hard copy and the summaries: an initialize
in the middle of one (issue 14, item 2), a held input past the maximum length (item 4, with
the engine's memory bounded for hours), the data lost (item 10)."""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np
import pytest
from rich.console import Console

from overplot.channels import Schema
from overplot.cli.tables import replay_summary
from overplot.compare.maneuver import (
    ENDINGS,
    INITIALIZE,
    LOST,
    QUIET,
    TOO_LONG,
    ManeuverState,
    ManeuverTracker,
)
from overplot.compare.replay import Engine, ManeuverResult, make_session, replay
from overplot.lti.card import ModelCard
from overplot.record import PREROLL_S, MetaEntry, Recorder, read_recording
from overplot.report import from_result
from overplot.report.summary_page import summary_text
from overplot.sim.flight import TELEMETRY_CHANNELS
from overplot.sim.pilot import script
from overplot.sim.run import Flight, fly
from overplot.telemetry.frame import Frame

DT_S = 0.025
SCHEMA = Schema.of(TELEMETRY_CHANNELS)


@pytest.fixture(scope="module")
def fig6() -> Flight:
    return fly(script("x29-fig6"), seed=5)


def frames_of(flight: Flight) -> list[Frame]:
    schema = Schema.of(flight.channels)
    return [Frame(t, schema, np.array([v[c] for c in schema.names])) for t, v in flight.frames]


# -- the tracker ------------------------------------------------------------------------------
def test_arming_during_a_maneuver_ends_it_as_halted_by_the_initialize() -> None:
    tracker = ManeuverTracker(quiet_s=1.0)
    tracker.arm(0.0)
    started, _ = tracker.update(1.0, {"pedal_in": 0.5})
    assert started is not None
    finished = tracker.arm(1.5)
    assert finished is started and finished.t_end == 1.5 and finished.halted_by == INITIALIZE
    assert finished.cut_short and tracker.current is None
    assert tracker.state is ManeuverState.ARMED


def test_a_held_input_is_closed_at_the_maximum_length_and_starts_nothing_while_held() -> None:
    tracker = ManeuverTracker(quiet_s=1.0, max_s=5.0)
    tracker.arm(0.0)
    ended = []
    second = None
    for k in range(1, 480):  # 10 s of a held pedal, then 0.5 s released, then a new input
        t = round(k * DT_S, 6)
        pedal = 0.0 if 10.0 <= t < 10.5 else 0.5
        started, finished = tracker.update(t, {"pedal_in": pedal})
        if finished is not None:
            ended.append(finished)
        if started is not None and started.number == 2:
            second = started
    assert second is not None and second.t_start == 10.5, "a new input after the release"
    first = ended[0]
    assert (first.number, first.halted_by) == (1, TOO_LONG) and first.cut_short
    assert first.t_end - first.t_start == pytest.approx(5.0)
    assert tracker.count == 2 and len(ended) == 1  # nothing started while the pedal stayed held


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_the_maximum_length_is_a_positive_number_of_seconds(bad: float) -> None:
    with pytest.raises(ValueError, match="maximum length"):
        ManeuverTracker(max_s=bad)


# -- the engine: an initialize mid-maneuver ---------------------------------------------------
def test_an_initialize_mid_maneuver_scores_logs_and_hands_it_on_before_the_initialize(
    fig6: Flight, demo_cards: dict[str, ModelCard], tmp_path: Path
) -> None:
    ended: list[ManeuverResult] = []
    engine = Engine(
        make_session(demo_cards, nonlinear=False),
        recorder=Recorder(tmp_path / "rec", meta=MetaEntry()),
        on_maneuver=ended.append,
        keep_all=False,
    )
    frames = frames_of(fig6)
    first_trim: dict[str, float] = {}
    for frame in frames:
        engine.feed(frame)
        if frame.t_s == pytest.approx(2.0):
            first_trim = engine.initialize()
        if frame.t_s == pytest.approx(6.0):  # the first doublet (5 s) is in progress
            assert engine.session.maneuvers.current is not None
            engine.initialize()
            break
    assert len(ended) == 1, "the maneuver in progress was handed on"
    result = ended[0]
    assert result.maneuver.halted_by == INITIALIZE and result.maneuver.t_end == pytest.approx(6.0)
    # its frames are its pre-roll and its ticks from its start to the initialize
    ticks = [p.t_s for p in result.paired]
    assert ticks[0] == pytest.approx(5.0 - PREROLL_S, abs=DT_S)
    assert ticks[-1] == pytest.approx(6.0)
    assert np.allclose(np.diff(ticks), DT_S)
    assert result.metrics["linear"]["q_dps"]["frames"] == len(ticks)
    # the hard copy's record is of the trim it was flown from, not the new one
    record = from_result(result)
    assert record.trim == first_trim != engine.session.trim
    assert record.halted_by == INITIALIZE
    assert summary_text(record)[0] == f"Maneuver 1: {ENDINGS[INITIALIZE]}"
    engine.finish()
    # the log: the maneuver's entry, then the new initialize
    log = [json.loads(line) for line in (tmp_path / "rec" / "log.jsonl").read_text().splitlines()]
    order = [(e["type"], e.get("action")) for e in log if e["type"] in ("action", "maneuver")]
    assert order == [("action", "initialize"), ("maneuver", None), ("action", "initialize")]
    entry = next(e for e in log if e["type"] == "maneuver")
    assert entry["halted_by"] == INITIALIZE and entry["t_end"] == pytest.approx(6.0)
    assert read_recording(tmp_path / "rec").maneuver_numbers == [1]


# -- the engine: a held input for hours -------------------------------------------------------
def test_two_hours_of_a_held_pedal_keep_the_engines_frames_bounded(
    demo_cards: dict[str, ModelCard],
) -> None:
    max_s = 120.0
    ended: list[ManeuverResult] = []
    engine = Engine(
        make_session(demo_cards, nonlinear=False, max_maneuver_s=max_s),
        on_maneuver=ended.append,
        keep_all=False,
    )
    trimmed = np.zeros(len(SCHEMA.names))
    held = trimmed.copy()
    held[SCHEMA.names.index("pedal_in")] = 0.5
    # the pedal is held for 50 minutes, released for 10 s, and so on, for two hours
    period_s, released_s = 3000.0, 10.0
    bound = round((max_s + 2 * PREROLL_S) / DT_S) + 1  # a maneuver, its pre-roll, the ring
    most = 0
    for k in range(round(2 * 3600 / DT_S)):
        t = k * DT_S
        pressed = t >= 2.0 and (t % period_s) < period_s - released_s
        engine.feed(Frame(t, SCHEMA, held if pressed else trimmed))
        if k == 40:
            engine.initialize()
        most = max(most, engine.retained_frames)
    assert most <= bound, (most, bound)
    # one maneuver a press (the two hours are three presses), each closed at the maximum
    assert [m.halted_by for m in engine.session.finished] == [TOO_LONG] * 3
    for m in engine.session.finished:
        assert m.t_end is not None and m.t_end - m.t_start == pytest.approx(max_s)
    # each hard copy: its pre-roll and its ticks up to the one that closed it
    assert [len(r.paired) for r in ended] == [round((max_s + PREROLL_S) / DT_S)] * 3


# -- the summary and the metrics --------------------------------------------------------------
def test_a_lost_maneuver_is_said_lost_and_every_initialize_is_listed(
    fig6: Flight, demo_cards: dict[str, ModelCard]
) -> None:
    frames = frames_of(fig6)
    # the data stops for 2 s in the middle of the slow doublet (7.0-8.4 s): lost there
    gapped = [f for f in frames if not 7.5 < f.t_s < 9.5]
    run = replay(gapped, demo_cards, nonlinear=False)
    metrics = run.metrics
    lost = [m for m in metrics["maneuvers"] if m["halted_by"] == LOST]
    assert len(lost) == 1 and lost[0]["cut_short"] and lost[0]["t_end"] == pytest.approx(7.5)
    assert all(not m["cut_short"] for m in metrics["maneuvers"] if m["halted_by"] == QUIET)
    times = metrics["initializations"]
    assert len(times) >= 2 and times == sorted(times) and metrics["init_t"] == times[-1]
    out = Console(width=120, record=True, file=io.StringIO())
    replay_summary(metrics, out=out)
    text = out.export_text()
    line = next(s for s in text.splitlines() if s.startswith(f"maneuver {lost[0]['number']} "))
    assert ENDINGS[LOST] in line and "up to then" in line
    first = text.splitlines()[0]
    assert f"initialized {len(times)} times, at " in first
    assert all(f"{t:.3f}" in first for t in times)


def test_a_halted_maneuver_ends_at_its_last_paired_frame(
    fig6: Flight, demo_cards: dict[str, ModelCard]
) -> None:
    """Halted (or ended by an initialize) on any frame, a maneuver ends at its last model
    tick: a frame's time ``k * dt`` may lie an ulp beyond the tick at that time (rounded),
    and a maneuver read back from its recording must hold its end (issue 17)."""
    frames = frames_of(fig6)
    for halt_k in range(210, 250):  # the input starts at 5 s (frame 200)
        for end in ("halt", "initialize"):
            session = make_session(demo_cards, nonlinear=False)
            ticks: list[float] = []
            for k, frame in enumerate(frames[:halt_k]):
                ticks += [p.t_s for p in session.process(frame)]
                if k == 40:
                    session.initialize()
            current = session.maneuvers.current
            assert current is not None
            session.halt() if end == "halt" else session.initialize()
            assert current.t_end == ticks[-1], (halt_k, end)
