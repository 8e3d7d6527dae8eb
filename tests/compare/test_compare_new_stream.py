"""A source whose time goes back is a new stream: two recordings back to back replay as two
streams, the second initialized on its own data (issue 14, item 1)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from overplot.channels import Schema
from overplot.compare.maneuver import ManeuverState
from overplot.compare.replay import replay
from overplot.compare.session import ComparisonSession
from overplot.lti.card import ModelCard
from overplot.record import MetaEntry, NewStreamEntry, Recorder, read_recording
from overplot.sim.pilot import script
from overplot.sim.run import fly
from overplot.telemetry.continuity import CONFIRM_FRAMES
from overplot.telemetry.frame import Frame


def _frames(name: str, seed: int) -> list[Frame]:
    flight = fly(script(name), seed=seed)
    schema = Schema.of(flight.channels)
    return [Frame(t, schema, np.array([v[c] for c in schema.names])) for t, v in flight.frames]


@pytest.fixture(scope="module")
def first() -> list[Frame]:
    return _frames("x29-fig6", 21)


@pytest.fixture(scope="module")
def second() -> list[Frame]:
    return _frames("x29-fig6", 22)


def _maneuvers(metrics: dict) -> list[tuple[float, float, float]]:
    return [
        (m["t_start"], m["t_end"], m["sources"]["linear"]["q_dps"]["tic"])
        for m in metrics["maneuvers"]
    ]


def test_two_recordings_back_to_back_replay_as_two_streams(
    demo_cards_true: dict[str, ModelCard], first: list[Frame], second: list[Frame], tmp_path: Path
) -> None:
    recorder = Recorder(tmp_path / "rec", meta=MetaEntry(source="test", testpoint="tp"))
    run = replay(first + second, demo_cards_true, recorder=recorder, nonlinear=False)
    alone = [
        replay(part, demo_cards_true, nonlinear=False)
        for part in (first, second[CONFIRM_FRAMES - 1 :])
    ]
    assert run.session.counters.new_streams == 1
    # The first frames of the new stream confirm it (refused as out of order); nothing else is.
    assert run.session.counters.rejected == {"out_of_order": CONFIRM_FRAMES - 1}
    # Each stream's maneuvers are those of the same stream replayed alone: the second was
    # initialized on its own trim, not compared against the first one's.
    got = _maneuvers(run.metrics)
    want = _maneuvers(alone[0].metrics) + _maneuvers(alone[1].metrics)
    assert len(got) == len(want) and len(want) >= 4
    for g, w in zip(got, want, strict=True):
        assert g == pytest.approx(w, rel=1e-9, abs=1e-12)
    (entry,) = read_recording(tmp_path / "rec").entries(NewStreamEntry)
    assert entry == NewStreamEntry(t=second[CONFIRM_FRAMES - 1].t_s, previous_t=first[-1].t_s)


def test_a_new_stream_ends_the_maneuver_in_progress_and_voids_the_trim(
    demo_cards_true: dict[str, ModelCard], first: list[Frame], second: list[Frame]
) -> None:
    session = ComparisonSession(demo_cards_true)
    cut = next(k for k, f in enumerate(first) if f.t_s >= 6.0)  # inside the doublets
    for frame in first[:cut]:
        session.process(frame)
        if frame.t_s == pytest.approx(2.0):
            session.initialize()
    assert session.maneuvers.state is ManeuverState.ACTIVE
    ended_at = first[cut - 1].t_s
    for frame in second[:CONFIRM_FRAMES]:
        assert session.process(frame) == []
    assert session.counters.new_streams == 1
    assert session.t_init is None and session.trim == {}
    assert session.maneuvers.state is ManeuverState.IDLE
    (maneuver,) = session.finished
    assert (maneuver.t_end, maneuver.halted_by) == (ended_at, "new stream")
    assert all(e.t_end is not None for e in session.events)
    assert session.stream_events == []
    assert [f.t_s for f in session.history] == [second[CONFIRM_FRAMES - 1].t_s]
    # The new stream is compared once initialized on its own data.
    trim = session.initialize()
    assert trim["q_dps"] == second[CONFIRM_FRAMES - 1].as_dict()["q_dps"]
    assert session.process(second[CONFIRM_FRAMES]) != []
