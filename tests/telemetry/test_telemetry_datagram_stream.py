"""The datagram stream: schemas, sequence numbers, time and bad values, each counted."""

from __future__ import annotations

import numpy as np

from overplot.channels import Schema
from overplot.telemetry.datagram import encode_data, encode_schema, schema_id
from overplot.telemetry.datagram_stream import DatagramStream

SCHEMA = Schema.of(["alpha_deg", "q_dps"])
SID = schema_id(SCHEMA)


def _data(seq: int, t_s: float, values=(1.0, 2.0), sid: int = SID) -> bytes:
    return encode_data(sid, seq, t_s, np.array(values, dtype=np.float64))


def _stream() -> DatagramStream:
    stream = DatagramStream()
    assert stream.feed(encode_schema(SCHEMA), "a") == []
    return stream


def _accepted(stream: DatagramStream, datagrams, addr="a") -> list[int]:
    return [f.seq for d in datagrams for f in stream.feed(d, addr)]


def test_frames_need_their_schema_announced_first() -> None:
    stream = DatagramStream()
    assert stream.feed(_data(0, 0.0), "a") == []
    stream.feed(encode_schema(SCHEMA), "a")
    (frame,) = stream.feed(_data(1, 0.025), "a")
    assert frame.schema == SCHEMA and frame.seq == 1 and frame.t_s == 0.025
    assert stream.counters["unknown_schema"] == 1 and stream.counters["frames"] == 1


def test_duplicates_late_datagrams_and_gaps() -> None:
    stream = _stream()
    got = _accepted(stream, [_data(s, s / 40) for s in (0, 1, 1, 3, 2, 4, 10)])
    assert got == [0, 1, 3, 4, 10]
    c = stream.counters
    assert (c["duplicate"], c["out_of_order"], c["missing"]) == (1, 1, 1 + 5)


def test_time_must_increase() -> None:
    stream = _stream()
    got = _accepted(stream, [_data(0, 1.0), _data(1, 0.5), _data(2, 1.0), _data(3, 1.1)])
    assert got == [0, 3] and stream.counters["time_not_increasing"] == 2


def test_a_restarted_sender_and_a_stuck_clock_resync() -> None:
    stream = _stream()
    assert _accepted(stream, [_data(5000, 100.0), _data(0, 0.0), _data(1, 0.025)]) == [5000, 0, 1]
    assert stream.counters["restarts"] == 1
    # Time jumped back with the numbering going on: refused 39 times, then taken as the new time.
    got = _accepted(stream, [_data(2 + k, 0.0 - 1.0 + k * 0.001) for k in range(45)])
    assert got == list(range(41, 47)) and stream.counters["resyncs"] == 1


def test_sequence_numbers_wrap() -> None:
    stream = _stream()
    assert _accepted(stream, [_data(2**32 - 1, 1.0), _data(0, 1.025)]) == [2**32 - 1, 0]


def test_nan_passes_as_missing_and_infinity_becomes_missing() -> None:
    stream = _stream()
    (frame,) = stream.feed(_data(0, 0.0, (np.nan, np.inf)), "a")
    assert np.isnan(frame.values).all()
    assert (stream.counters["nan_values"], stream.counters["inf_values"]) == (1, 1)
    assert stream.feed(_data(1, np.nan), "a") == [] and stream.counters["bad_time"] == 1


def test_schema_change_mid_stream() -> None:
    stream = _stream()
    other = Schema.of(["alpha_deg", "q_dps", "nz_g"])
    stream.feed(_data(0, 0.0), "a")
    stream.feed(encode_schema(other), "a")
    (frame,) = stream.feed(_data(1, 0.025, (1.0, 2.0, 3.0), sid=schema_id(other)), "a")
    assert frame.schema == other and stream.counters["schema_changes"] == 1
    assert stream.schema(SID) == SCHEMA  # the old one is still known for late data


def test_senders_are_tracked_apart_and_memory_is_bounded() -> None:
    stream = DatagramStream(max_senders=2, max_schemas=1)
    stream.feed(encode_schema(SCHEMA), "a")
    assert _accepted(stream, [_data(7, 1.0)], "a") == [7]
    assert _accepted(stream, [_data(7, 1.0)], "b") == [7]  # the same numbers from another sender
    stream.feed(_data(0, 0.0), "c")
    assert stream.counters["senders_forgotten"] == 1
    # "a" is forgotten: its new announcement is a stranger's and keeps the schema in use
    stream.feed(encode_schema(Schema.of(["beta_deg"])), "a")
    assert stream.counters["schemas_forgotten"] == 1 and stream.schema(SID) is not None
    # "c" sends data (still remembered): its schema change replaces it
    stream.feed(encode_schema(Schema.of(["beta_deg"])), "c")
    assert stream.counters["schemas_forgotten"] == 2 and stream.schema(SID) is None


def test_garbage_is_counted_never_raised() -> None:
    stream = _stream()
    for junk in (b"", b"x" * 11, b"OVPL\x09" + b"\0" * 20, b"\xff" * 70_000):
        assert stream.feed(junk, "a") == []
    assert stream.counters["datagrams"] == 5
    assert sum(stream.counters[r] for r in ("truncated", "bad_version", "oversized")) == 4


def test_a_jump_ahead_beyond_the_window_is_a_restart_not_a_loss() -> None:
    stream = DatagramStream(reorder_window=100)
    stream.feed(encode_schema(SCHEMA), "a")
    sent = [_data(0, 0.0), _data(50, 0.1), _data(2**31, 0.2), _data(2**31 + 1, 0.3)]
    got = _accepted(stream, sent)
    assert got == [0, 50, 2**31, 2**31 + 1]
    assert stream.counters["missing"] == 49 and stream.counters["restarts"] == 1


def test_announcements_from_other_sockets_never_evict_the_live_schema() -> None:
    # Issue 14: 100k announcements of other schemas from 100 sockets made the live sender's
    # data unknown_schema. Data decoded with a schema keeps it remembered.
    stream = _stream()
    assert _accepted(stream, [_data(0, 0.0)]) == [0]
    for k in range(100 * 200):
        other = Schema.of([f"x{k}_deg"])
        stream.feed(encode_schema(other), ("flood", k % 100))
    assert stream.counters["schemas_forgotten"] > 0
    assert _accepted(stream, [_data(1, 0.025)]) == [1]
    assert stream.counters["unknown_schema"] == 0
    assert len(stream._schemas) <= 64  # memory stays bounded
