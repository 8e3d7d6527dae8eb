"""Derived channels and the card's limits at the server: ``POST /api/derived`` checks the
expression and its unit, the channel is computed once for every viewer and sent as a column
of each frame; the session message carries the card's limits by the column they are drawn on
(a surface's travel, its rate limit on its rate column ``elevator_dps``)."""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
import pytest
from websockets.sync.client import connect

from overplot.bank.bank import ModelBank

TESTPOINT = "DEMO-TP1-600FPS-H10K"


@pytest.fixture(scope="module")
def running(start_display: Callable[..., Any]) -> Iterator[Any]:
    with start_display() as server:
        yield server


def frames_of(running: Any, count: int) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """The session and the next ``count`` frames a new viewer is sent."""
    url = running.url.replace("http://", "ws://") + "ws"
    session: dict[str, Any] = {}
    frames: list[dict[str, Any]] = []
    with connect(url, open_timeout=5) as ws:
        while len(frames) < count:
            message = json.loads(ws.recv(timeout=5))
            if message["type"] == "session":
                session, frames = message, []
            elif message["type"] == "frame" and session:
                frames.append(message)
    return session, frames


def test_defining_needs_the_token_and_a_right_expression(running: Any) -> None:
    body = {"name": "nz_minus_1_g", "expression": "nz_g - 1"}
    assert running.post("/api/derived", body)[0] == 403
    for wrong, words in (
        ({"name": "x_g", "expression": "nx_g - 1"}, "unknown channel 'nx_g'"),
        ({"name": "x_deg", "expression": "alpha_deg + q_dps"}, "cannot add dps to deg"),
        ({"name": "x_dps", "expression": "nz_g - 1"}, "'x_dps' states its unit as dps"),
        ({"name": "x_g", "expression": "__import__('os')"}, "is not allowed"),
    ):
        code, answer = running.post("/api/derived", wrong, token=running.token)
        assert code == 400 and words in answer["error"] and "\n" not in answer["error"]
    assert running.post("/api/derived", {"name": "x_g"}, token=running.token)[0] == 404


def test_a_derived_channel_is_a_column_of_every_frame(running: Any) -> None:
    body = {"name": "nz_minus_1_g", "expression": "nz_g - 1"}
    code, answer = running.post("/api/derived", body, token=running.token)
    assert code == 200 and answer["derived"] == [body], answer
    session, frames = frames_of(running, 40)
    names = [c["name"] for c in session["channels"]]
    column = session["channels"][names.index("nz_minus_1_g")]
    assert column["title"] == "nz_g - 1" and column["unit"] == "g"
    assert session["derived"] == [body]
    k, nz = names.index("nz_minus_1_g"), names.index("nz_g")
    assert not session["initialized"]  # absolute values: nz_g - 1 exactly (5 decimals)
    for f in frames:
        assert f["flight"][k] == pytest.approx(f["flight"][nz] - 1.0, abs=2e-5)
    code, answer = running.post("/api/derived", {"name": "nz_minus_1_g"}, token=running.token)
    assert code == 200 and answer["derived"] == []


def test_the_card_limits_are_on_the_surface_and_rate_columns(running: Any, bank: ModelBank) -> None:
    limits = {}
    for card in bank.cards(TESTPOINT).values():
        limits |= card.limits
    elevator = limits["elevator_deg"]
    assert elevator.rate_dps is not None
    session, _ = frames_of(running, 1)
    columns = {c["name"]: c for c in session["channels"]}
    assert columns["elevator_deg"]["limits"] == {"min": elevator.min, "max": elevator.max}
    assert columns["elevator_dps"]["limits"] == {
        "min": -elevator.rate_dps,
        "max": elevator.rate_dps,
    }
    assert columns["elevator_dps"]["unit"] == "deg/s"
    assert columns["q_dps"]["limits"] is None


def test_the_rate_column_is_the_surface_position_s_slope(
    running: Any, wait: Callable[..., None]
) -> None:
    """``elevator_dps`` against central differences of ``elevator_deg`` in the same frames,
    ``rate_delay_s`` earlier (the display rate's delay, ``compare.rates``)."""
    from overplot.compare.rates import SlopeEstimator

    running.initialize_when_quiet()
    running.feeder.release()  # the doublets: the elevator moves
    _, frames = frames_of(running, 1)
    session, frames = frames_of(running, 160)  # 4 s of paired frames
    running.feeder.quiet()
    assert running.post("/api/halt", {}, token=running.token)[0] == 200  # printed before the stop
    wait(lambda: running.get("/api/reports")[1]["reports"], timeout_s=60, what="the hard copy")
    names = [c["name"] for c in session["channels"]]
    e, r = names.index("elevator_deg"), names.index("elevator_dps")
    t = np.array([f["t"] for f in frames])
    position = np.array([f["flight"][e] for f in frames], dtype=float)
    rate = np.array([f["flight"][r] for f in frames], dtype=float)
    slope = np.gradient(position, t)
    delay_s = SlopeEstimator(dt_s=session["dt_s"]).delay_s
    expected = np.interp(t - delay_s, t, slope)
    inside = t - delay_s > t[0] + 0.1
    peak = np.max(np.abs(slope[inside]))
    assert peak > 5.0  # the doublets moved it
    assert np.sqrt(np.mean((rate[inside] - expected[inside]) ** 2)) < 0.15 * peak
