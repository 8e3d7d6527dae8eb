"""The live session, frame by frame without a server: what the viewers are sent before and after
initialize, the tolerance bands, the events against the simulator's truth, the actions."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np
import pytest

from overplot.bank.bank import ModelBank
from overplot.channels import Schema
from overplot.compare.noise import BAND_NOISE_SIGMA
from overplot.compare.replay import make_session
from overplot.compare.session import ComparisonSession
from overplot.lti.card import ModelCard, Tolerance
from overplot.pool import DataPool
from overplot.server.fanout import Broadcaster, Viewer
from overplot.server.live import LiveSession
from overplot.server.messages import RequestError
from overplot.server.telemetry_stats import TelemetryStats
from overplot.sim.pilot import script
from overplot.sim.run import fly
from overplot.telemetry.continuity import CONFIRM_FRAMES
from overplot.telemetry.frame import Frame

TESTPOINT = "DEMO-TP1-600FPS-H10K"


def live_session(bank: ModelBank, **options: Any) -> tuple[LiveSession, Viewer]:
    hub = Broadcaster(max_frames=100_000)
    viewer = hub.join(peer="test")
    live = LiveSession(bank=bank, frames=DataPool(), viewers=hub, stats=TelemetryStats(), **options)
    return live, viewer


def received(viewer: Viewer) -> list[dict[str, Any]]:
    return [json.loads(m) for m in viewer.drain()]


def of_type(messages: list[dict[str, Any]], kind: str) -> list[dict[str, Any]]:
    return [m for m in messages if m["type"] == kind]


def column(message: dict[str, Any], session: dict[str, Any], channel: str) -> int:
    return [c["name"] for c in session["channels"]].index(channel)


def test_before_initialize_the_measured_values_go_out_absolute(
    bank: ModelBank, flight_frames: list[Frame]
) -> None:
    live, viewer = live_session(bank, testpoint=TESTPOINT)
    for frame in flight_frames[:40]:
        live.process(frame)
    got = received(viewer)
    session = of_type(got, "session")[-1]
    frames = of_type(got, "frame")
    assert session["testpoint"] == TESTPOINT and session["initialized"] is False
    assert len(frames) == 40 and all(f["init"] is False and f["pred"] == {} for f in frames)
    k = column(frames[0], session, "nz_g")
    # level flight: the measured normal load factor is about +1 g, not its perturbation
    assert abs(np.mean([f["flight"][k] for f in frames]) - 1.0) < 0.02
    assert [f["t"] for f in frames] == [round(f.t_s, 6) for f in flight_frames[:40]]


def test_initialize_zeroes_the_offsets_and_starts_the_predictions(
    bank: ModelBank, flight_frames: list[Frame]
) -> None:
    live, viewer = live_session(bank, testpoint=TESTPOINT)
    for frame in flight_frames[:80]:  # two trimmed seconds
        live.process(frame)
    trim = live.initialize()
    assert 0.9 < trim["nz_g"] < 1.1 and trim["alpha_deg"] > 1.0
    for frame in flight_frames[80:160]:  # still trimmed
        live.process(frame)
    got = received(viewer)
    session = of_type(got, "session")[-1]
    assert session["initialized"] is True and session["t_init"] == pytest.approx(
        flight_frames[79].t_s
    )
    assert session["trim"]["alpha_deg"] == pytest.approx(trim["alpha_deg"], abs=1e-4)
    after = [f for f in of_type(got, "frame") if f["init"]]
    # one paired frame per model tick from t_init (the tick at t_init itself included)
    assert [f["t"] for f in after] == [round(f.t_s, 6) for f in flight_frames[79:160]]
    assert all("linear" in f["pred"] for f in after)
    for channel in ("alpha_deg", "theta_deg", "nz_g", "q_dps", "elevator_deg"):
        k = column(after[0], session, channel)
        flight = np.array([f["flight"][k] for f in after])
        linear = np.array([f["pred"]["linear"][k] for f in after])
        assert abs(flight.mean()) < 0.05 * max(1.0, abs(trim[channel])), channel
        assert np.all(np.abs(linear) < 0.05), channel  # no input yet: the models stay at zero
    # the tolerance band: the card's absolute tolerance while the measured peak is small,
    # widened by the gyro's noise measured in the trim window (root-sum-square, 3 sigma)
    tolerance = {c["name"]: c["tolerance"] for c in session["channels"]}
    k = column(after[0], session, "q_dps")
    noise = live.engine.session.noise["q_dps"]
    assert 0.02 < noise < 0.1  # the simulator's gyro: 0.05 deg/s
    assert tolerance["q_dps"]["abs"] == 2.0
    assert after[-1]["w"][k] == pytest.approx(math.hypot(2.0, BAND_NOISE_SIGMA * noise), abs=2e-5)


def test_the_rap_s_rate_saturation_is_sent_where_the_simulator_saw_it(
    bank: ModelBank, flight_frames: list[Frame]
) -> None:
    truth = fly(script("x29-fig6")).truth["limits"]
    live, viewer = live_session(bank, testpoint=TESTPOINT)
    for frame in flight_frames[:40]:
        live.process(frame)
    live.initialize()
    for frame in flight_frames[40:]:
        live.process(frame)
    events = of_type(received(viewer), "events")[-1]["events"]
    saturations = [e for e in events if e["kind"] == "rate_saturation"]
    assert saturations and all(e["channel"] == "elevator_deg" for e in saturations)
    true_start = min(s["t_start"] for s in truth if s["kind"] == "rate")
    true_end = max(s["t_end"] for s in truth if s["kind"] == "rate")
    assert true_start - 0.1 <= saturations[0]["t_start"] <= true_end
    status = live.status()
    assert status["maneuver"]["count"] >= 1 and status["engine"]["paired"] > 700


def test_auto_initialize_waits_for_a_trimmed_aircraft(
    bank: ModelBank, flight_frames: list[Frame]
) -> None:
    live, viewer = live_session(bank, testpoint=TESTPOINT, auto_initialize=True)
    for frame in flight_frames[:200]:
        live.process(frame)
    assert live.engine is not None
    t_init = live.engine.session.t_init
    assert t_init is not None and 0.9 <= t_init < 5.0  # quiet for a second, before the doublet
    assert of_type(received(viewer), "session")[-1]["initialized"] is True


def test_the_operator_s_actions_are_checked(bank: ModelBank, flight_frames: list[Frame]) -> None:
    live, _ = live_session(bank)
    with pytest.raises(RequestError, match="no test point selected") as refused:
        live.initialize()
    assert refused.value.status == 409
    with pytest.raises(RequestError, match="no test point 'TP-NONE'") as refused:
        live.select("TP-NONE")
    assert refused.value.status == 404
    live.select(TESTPOINT)
    with pytest.raises(RequestError, match="no flight data yet") as refused:
        live.initialize()
    assert refused.value.status == 409
    for frame in flight_frames[:40]:
        live.process(frame)
    live.initialize()
    assert live.halt() is None  # armed, no maneuver in progress
    for frame in flight_frames[40:240]:  # the first doublet starts at 5 s
        live.process(frame)
    assert live.status()["maneuver"]["state"] == "active"
    assert live.halt() == 1
    assert live.status()["maneuver"]["state"] == "armed"


def test_a_new_test_point_is_primed_from_the_pool_history(
    bank: ModelBank, flight_frames: list[Frame]
) -> None:
    pool: DataPool[Frame] = DataPool()
    hub = Broadcaster(max_frames=10_000)
    live = LiveSession(
        bank=bank, frames=pool, viewers=hub, stats=TelemetryStats(), testpoint=TESTPOINT
    )
    for frame in flight_frames[:40]:
        pool.publish(frame)
        live.process(frame)
    live.select("DEMO-TP2-500FPS-H05K")
    live.initialize()  # at once: the new session was given the recent frames
    assert live.engine is not None and live.engine.session.t_init == flight_frames[39].t_s


def test_a_late_viewer_gets_the_history(bank: ModelBank, flight_frames: list[Frame]) -> None:
    live, _ = live_session(bank, testpoint=TESTPOINT)
    for frame in flight_frames[:100]:
        live.process(frame)
    history = json.loads(live.history())
    assert history["type"] == "history" and len(history["frames"]) == 100
    assert history["frames"][-1]["t"] == round(flight_frames[99].t_s, 6)


def test_frames_without_the_model_inputs_are_counted_not_fatal(
    bank: ModelBank, flight_frames: list[Frame]
) -> None:
    live, viewer = live_session(bank, testpoint=TESTPOINT)
    for frame in flight_frames[:40]:
        live.process(frame)
    live.initialize()
    partial = Schema.of(["q_dps", "alpha_deg"])
    t0 = flight_frames[39].t_s
    for k in range(1, 5):
        live.process(Frame(t0 + 0.025 * k, partial, np.array([0.1, 1.7])))
    assert live.internal_errors == 0
    rejected = live.status()["telemetry"]["rejected"]
    assert any(reason.startswith("engine_missing input") for reason in rejected)
    sessions = of_type(received(viewer), "session")
    assert [c["name"] for c in sessions[-1]["channels"]][:2] == ["alpha_deg", "q_dps"]


def test_after_a_halt_the_viewers_get_the_maneuver_s_quick_look(
    bank: ModelBank, flight_frames: list[Frame]
) -> None:
    live, viewer = live_session(bank, testpoint=TESTPOINT)
    for frame in flight_frames[:40]:
        live.process(frame)
    live.initialize()
    for frame in flight_frames[40:400]:
        live.process(frame)
    assert live.halt() == 1
    live.hard_copies[-1].result(timeout=60)  # the printer process has worked it out
    live.process(flight_frames[400])  # and it goes out with the next frame
    looks = of_type(received(viewer), "quicklook")
    assert looks and looks[-1]["maneuver"] == 1
    text = "\n".join(looks[-1]["lines"])
    assert "pitch mode" in text and "flight" in text and "nonlinear" in text


def test_the_bands_are_the_card_s_tolerances_about_each_maneuver_s_peak(
    bank: ModelBank, flight_frames: list[Frame]
) -> None:
    """Each paired frame's ``w`` is max(abs, rel * the largest measured magnitude so far),
    widened by the channel's noise from the trim window (``compare.noise.widened``), the
    peak counted from initialize and again from each maneuver's first tick on. The cards'
    relative tolerances are made the wider here, so that the peak and its restarts show."""
    tolerances: dict[str, Tolerance] = {}

    def wide(cards: Mapping[str, ModelCard]) -> ComparisonSession:
        changed = {}
        for axis, card in cards.items():
            bands = {c: Tolerance(abs=0.1 * t.abs, rel=0.3) for c, t in card.tolerances.items()}
            tolerances.update(bands)
            changed[axis] = replace(card, tolerances=bands)
        return make_session(changed)

    live, viewer = live_session(bank, testpoint=TESTPOINT, make_session=wide)
    for frame in flight_frames[:40]:
        live.process(frame)
    live.initialize()
    for frame in flight_frames[40:]:
        live.process(frame)
    got = received(viewer)
    names = [c["name"] for c in of_type(got, "session")[-1]["channels"]]
    paired = [f for f in of_type(got, "frame") if f["init"] and f["w"]]
    banded = [c for c in names if c in tolerances]
    assert banded and len({f["m"] for f in paired} - {0}) >= 2  # bands restarted at least twice
    relative = restarted = 0
    for channel in banded:
        k = names.index(channel)
        tol = tolerances[channel]
        peak, maneuver = 0.0, 0
        for f in paired:
            if f["m"] and f["m"] != maneuver:
                restarted += tol.rel * peak > tol.abs
                peak = 0.0
            maneuver = f["m"]
            peak = max(peak, abs(f["flight"][k]))
            noise = BAND_NOISE_SIGMA * live.engine.session.noise[channel]
            expected = math.hypot(max(tol.abs, tol.rel * peak), noise)
            assert f["w"][k] == pytest.approx(expected, abs=2e-5), (channel, f["t"])
            relative += tol.rel * peak > tol.abs
    assert relative > 0 and restarted > 0  # the relative band was the wider, and was restarted
    unbanded = [names.index(c) for c in names if c not in tolerances]
    assert all(f["w"][k] is None for f in paired for k in unbanded)


def test_a_restarted_source_is_a_new_stream_that_one_initialize_recovers(
    bank: ModelBank, flight_frames: list[Frame]
) -> None:
    # Issue 14: the engine refused every frame of a restarted sender while the status said
    # 40 Hz and viewers got nothing. Now: a new stream, said, and recovered by one initialize.
    now = [0.0]
    hub = Broadcaster(max_frames=100_000)
    viewer = hub.join(peer="test")
    stats = TelemetryStats(clock=lambda: now[0])
    live = LiveSession(bank=bank, frames=DataPool(), viewers=hub, stats=stats, testpoint=TESTPOINT)

    def fly_(frames: list[Frame]) -> None:
        for frame in frames:
            now[0] += 0.025
            live.process(frame)

    fly_(flight_frames[:120])
    live.initialize()
    fly_(flight_frames[120:])
    received(viewer)
    assert live.status()["telemetry"]["new_streams"] == 0
    now[0] += 5.0  # the first run has ended: its last data is no trim to initialize on
    with pytest.raises(RequestError, match="no live flight data") as refused:
        live.initialize()
    assert refused.value.status == 409
    fly_(flight_frames[:40])  # the same flight again, its time from zero
    status = live.status()
    telemetry = status["telemetry"]
    assert telemetry["new_streams"] == 1
    assert telemetry["stream"]["previous_t_end_s"] == flight_frames[-1].t_s
    assert telemetry["stream"]["t_start_s"] == flight_frames[CONFIRM_FRAMES - 1].t_s
    assert not telemetry["stale"] and telemetry["frame_rate_hz"] == pytest.approx(40.0)
    assert telemetry["rejected"] == {"engine_out_of_order": CONFIRM_FRAMES - 1}
    assert status["initialized"] is False and status["maneuver"]["state"] == "idle"
    got = received(viewer)
    assert of_type(got, "session")[-1]["initialized"] is False
    frames = of_type(got, "frame")  # the new stream's frames go out, absolute
    assert len(frames) == 40 - (CONFIRM_FRAMES - 1) and not any(f["init"] for f in frames)
    assert frames[-1]["src"] == pytest.approx(flight_frames[39].t_s)
    trim = live.initialize()  # on the new stream's last half second, not the old run's
    t_init = flight_frames[39].t_s
    window = [f.as_dict()["q_dps"] for f in flight_frames[:40] if f.t_s >= t_init - 0.5 - 1e-9]
    assert trim["q_dps"] == pytest.approx(np.mean(window), rel=1e-12)
    fly_(flight_frames[40:80])
    frames = of_type(received(viewer), "frame")  # every model tick from t_init on, paired
    ticks = round((flight_frames[79].t_s - t_init) / 0.025) + 1
    assert len(frames) == ticks and all(f["init"] and f["pred"] for f in frames)


def test_frames_the_engine_refuses_make_the_status_stale(
    bank: ModelBank, flight_frames: list[Frame]
) -> None:
    now = [0.0]
    stats = TelemetryStats(clock=lambda: now[0])
    live = LiveSession(
        bank=bank, frames=DataPool(), viewers=Broadcaster(), stats=stats, testpoint=TESTPOINT
    )
    for frame in flight_frames[:40]:
        now[0] += 0.025
        live.process(frame)
    for _ in range(40):  # the last frame again and again: duplicates, refused
        now[0] += 0.025
        live.process(flight_frames[39])
    telemetry = live.status()["telemetry"]
    assert telemetry["frames_accepted"] == 40 and telemetry["stale"]
    assert telemetry["rejected"] == {"engine_duplicate": 40}
