"""What viewers and operators send in is checked: (input, expected status, message) tables."""

from __future__ import annotations

import json
import math

import pytest

from overplot.compare.detectors import Event
from overplot.compare.session import PairedFrame
from overplot.server import incoming, messages
from overplot.server.messages import RequestError


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ("not json", "message is not valid JSON"),
        (b"\xff\xfe", "message is not valid JSON"),
        ("[1, 2]", "message must be a JSON object, got list"),
        ('{"type": "initialize"}', "unknown message type 'initialize': expected 'ping'"),
        ('{"id": 1}', "unknown message type None"),
        ('{"type": "ping", "id": "one"}', "ping id must be an integer, got 'one'"),
        ('{"type": "ping", "id": true}', "ping id must be an integer, got True"),
        ('{"type": "ping", "cmd": "rm"}', "unknown field(s) ['cmd'] in ping"),
        ("x" * 2000, "message of 2000 bytes is longer than 1024"),
        ('{"type": "ack"}', "ack frames must be a count (an integer >= 0), got None"),
        ('{"type": "ack", "frames": -1}', "ack frames must be a count"),
        ('{"type": "ack", "frames": 3, "all": true}', "unknown field(s) ['all'] in ack"),
    ],
)
def test_bad_viewer_messages_are_refused_with_a_message(data: str | bytes, message: str) -> None:
    with pytest.raises(RequestError) as refused:
        incoming.client_message(data)
    assert str(refused.value).startswith(message)
    assert refused.value.status == 400


def test_a_ping_is_accepted() -> None:
    assert incoming.client_message('{"type": "ping", "id": 7}') == {"type": "ping", "id": 7}


ALLOWED = {"name": str, "window_s": float}


@pytest.mark.parametrize(
    ("data", "content_type", "status", "message"),
    [
        (b"{", "application/json", 400, "body is not valid JSON"),
        (b'"name"', "application/json", 400, "body must be a JSON object, got str"),
        (b'{"name": 5}', "application/json", 400, "'name' must be str, got 5"),
        (b'{"window_s": "1"}', "application/json", 400, "'window_s' must be float, got '1'"),
        (b'{"window_s": false}', "application/json", 400, "'window_s' must be float, got False"),
        (b'{"path": "/etc"}', "application/json", 400, "unknown field(s) ['path'] in body"),
        (b'{"name": "x"}', "text/plain", 415, "expected Content-Type application/json"),
        (b'{"name": "x"}', None, 415, "expected Content-Type application/json, got None"),
        (b"{" + b" " * 5000 + b"}", "application/json", 413, "body of 5002 bytes is over 4096"),
    ],
)
def test_bad_bodies_are_refused(
    data: bytes, content_type: str | None, status: int, message: str
) -> None:
    with pytest.raises(RequestError) as refused:
        incoming.body(data, content_type, allowed=ALLOWED)
    assert refused.value.status == status
    assert str(refused.value).startswith(message)


def test_good_bodies() -> None:
    assert incoming.body(b"", None, allowed=ALLOWED) == {}
    assert incoming.body(
        b'{"window_s": 1}', "application/json; charset=utf-8", allowed=ALLOWED
    ) == {"window_s": 1}


def test_values_on_the_wire_are_rounded_and_missing_ones_are_null() -> None:
    row = {"q_dps": 1.234567891, "nz_g": math.nan, "p_dps": math.inf}
    assert messages.values(row, ["q_dps", "nz_g", "p_dps", "r_dps"]) == [1.23457, None, None, None]
    frame = messages.encode({"type": "frame", "flight": messages.values(row, ["nz_g"])})
    assert json.loads(frame) == {"type": "frame", "flight": [None]}


def test_history_joins_encoded_frames_without_re_encoding() -> None:
    frames = [messages.encode({"type": "frame", "t": t}) for t in (0.0, 0.025)]
    assert json.loads(messages.history(frames)) == {
        "type": "history",
        "frames": [{"type": "frame", "t": 0.0}, {"type": "frame", "t": 0.025}],
    }
    assert json.loads(messages.history([])) == {"type": "history", "frames": []}


# -- what goes out: the fields of docs/display.md and the ``messages`` docstring --------------
FRAME_FIELDS = {"type", "t", "src", "init", "m", "b", "flight", "pred", "w"}


def test_a_telemetry_frame_has_no_predictions_and_no_bands() -> None:
    sent = json.loads(
        messages.frame(
            src_s=1.0000004, initialized=False, channels=["q_dps", "nz_g"], flight={"nz_g": 1.0}
        )
    )
    assert set(sent) == FRAME_FIELDS
    assert sent == {
        "type": "frame",
        "t": 1.0,
        "src": 1.0,
        "init": False,
        "m": 0,
        "b": False,
        "flight": [None, 1.0],
        "pred": {},
        "w": [],
    }


def test_a_model_tick_has_a_value_per_channel_for_each_source_and_band() -> None:
    channels = ["q_dps", "alpha_deg", "stick_pitch_in"]
    tick = PairedFrame(
        t_s=2.5,
        maneuver=3,
        flight={"q_dps": 1.5, "alpha_deg": -0.25},
        predicted={"linear": {"q_dps": 1.25}, "nonlinear": {"q_dps": 1.0, "alpha_deg": 0.0}},
        rates_dps={},
        bridged=True,
        bands={"q_dps": 2.0, "alpha_deg": 0.5},
    )
    row = {**tick.flight, "stick_pitch_in": 0.5}
    sent = json.loads(
        messages.frame(src_s=2.51, initialized=True, channels=channels, flight=row, tick=tick)
    )
    assert set(sent) == FRAME_FIELDS
    assert (sent["t"], sent["src"], sent["init"], sent["m"], sent["b"]) == (
        2.5,
        2.51,
        True,
        3,
        True,
    )
    assert sent["flight"] == [1.5, -0.25, 0.5]
    assert sent["pred"] == {"linear": [1.25, None, None], "nonlinear": [1.0, 0.0, None]}
    assert sent["w"] == [2.0, 0.5, None]


def test_events_give_kind_channel_span_and_detail() -> None:
    shown = [
        Event("rate_saturation", "elevator_deg", 5.123456789, 5.5, detail=""),
        Event("divergence", "q_dps", 7.0, None, detail="linear"),
    ]
    assert json.loads(messages.events(shown)) == {
        "type": "events",
        "events": [
            {
                "kind": "rate_saturation",
                "channel": "elevator_deg",
                "t_start": 5.12346,
                "t_end": 5.5,
                "detail": "",
            },
            {
                "kind": "divergence",
                "channel": "q_dps",
                "t_start": 7.0,
                "t_end": None,
                "detail": "linear",
            },
        ],
    }


def test_the_replies_and_the_pushed_messages() -> None:
    verdict = {"channel": "q_dps", "source": "linear", "verdict": "agrees", "tic": 0.1}
    assert json.loads(messages.quicklook(2, ("a", "b"), [verdict])) == {
        "type": "quicklook",
        "maneuver": 2,
        "lines": ["a", "b"],
        "verdicts": [verdict],
    }
    assert json.loads(messages.status({"viewers": 1})) == {"type": "status", "viewers": 1}
    assert json.loads(messages.pong(7, server_time_s=12.5)) == {
        "type": "pong",
        "id": 7,
        "server_time": 12.5,
    }
    assert json.loads(messages.error("no")) == {"type": "error", "message": "no"}
