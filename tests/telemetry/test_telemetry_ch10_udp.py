"""Chapter 10 over UDP: transfer header Format 1, segmentation and reassembly."""

from __future__ import annotations

import datetime as dt
import random
import struct

import numpy as np
import pytest

from overplot.channels import Schema
from overplot.errors import DecodeError
from overplot.telemetry.ch10_udp import Ch10UdpStream, Reassembler, datagrams, decode_transfer
from overplot.telemetry.ch10_writer import Ch10Writer
from overplot.telemetry.frame import Frame

SCHEMA = Schema.of(["alpha_deg", "q_dps", "nz_g"])


def _packet(ch10, size_words: int = 600) -> bytes:
    return ch10.setup_packet(b"X\\Y:" + b"z" * (2 * size_words) + b";")


def test_a_small_packet_goes_whole_behind_a_four_byte_header(ch10) -> None:
    packet = ch10.time_packet(0, dt.datetime(2026, 1, 1))
    (one,) = datagrams(packet, 0x123456)
    assert struct.unpack_from("<I", one)[0] == 0x123456 << 8 | 0 << 4 | 1
    assert one[4:] == packet


def test_a_large_packet_goes_as_segments(ch10) -> None:
    packet = _packet(ch10)
    parts = datagrams(packet, 2**24 - 1, mtu_bytes=200)
    assert all(len(p) <= 200 for p in parts) and len(parts) == -(-len(packet) // 188)
    offsets = []
    for k, part in enumerate(parts):
        word0, channel, channel_seq, offset = struct.unpack_from("<IHBxI", part)
        assert word0 == ((2**24 - 1 + k) % 2**24) << 8 | 1 << 4 | 1
        assert (channel, channel_seq) == (0, packet[13])
        offsets.append(offset)
    assert b"".join(p[12:] for p in parts) == packet and offsets == list(range(0, len(packet), 188))


@pytest.mark.parametrize("order", ["in order", "reversed", "shuffled"])
def test_segments_reassemble_in_any_order(ch10, order: str) -> None:
    packet = _packet(ch10)
    headers = [decode_transfer(d) for d in datagrams(packet, 0, mtu_bytes=300)]
    if order == "reversed":
        headers.reverse()
    elif order == "shuffled":
        random.Random(4).shuffle(headers)
    joiner = Reassembler(counters=__import__("collections").Counter())
    results = [joiner.add(h) for h in headers]
    assert results[:-1] == [None] * (len(headers) - 1) and results[-1] == packet


def _with_sequence(packet: bytes, sequence: int) -> bytes:
    from overplot.telemetry.ch10_packet import header_checksum

    raw = bytearray(packet)
    raw[13] = sequence
    struct.pack_into("<H", raw, 22, header_checksum(bytes(raw[:22])))
    return bytes(raw)


def test_lost_duplicate_and_overlapping_segments(ch10) -> None:
    from collections import Counter

    counters: Counter[str] = Counter()
    joiner = Reassembler(counters, max_partial=2)
    packets = [
        _with_sequence(ch10.setup_packet(b"A\\B:" + bytes([65 + k]) * 900 + b";"), k)
        for k in range(3)
    ]
    split = [[decode_transfer(d) for d in datagrams(p, 0, mtu_bytes=400)] for p in packets]
    joiner.add(split[0][0])
    joiner.add(split[0][0])  # the same segment twice
    assert counters["duplicate_segments"] == 1
    for k in (1, 2):  # two more packets begin: the first (its tail lost) is given up
        joiner.add(split[k][0])
    assert counters["incomplete_packets"] == 1
    h = split[1][1]
    overlapping = type(h)(
        h.seq, h.message_type, h.channel_id, h.channel_sequence, h.offset - 8, h.payload
    )
    joiner.add(overlapping)
    assert [joiner.add(s) for s in split[1][1:]][-1] is None and counters["bad_segments"] == 1


@pytest.mark.parametrize(
    ("raw", "reason"),
    [
        (b"\x01\x00", "truncated"),
        (struct.pack("<I", 2), "bad_version"),
        (struct.pack("<I", 0x31), "bad_kind"),
        (struct.pack("<III", 0x11, 0, 0), "truncated"),
    ],
)
def test_bad_transfer_headers(raw: bytes, reason: str) -> None:
    with pytest.raises(DecodeError) as info:
        decode_transfer(raw)
    assert info.value.reason == reason


class _Collect:
    periodic_setup = True

    def __init__(self, mtu: int) -> None:
        self.sent: list[bytes] = []
        self.seq = 0
        self.mtu = mtu

    def write_packet(self, packet: bytes) -> None:
        for d in datagrams(packet, self.seq, mtu_bytes=self.mtu):
            self.sent.append(d)
            self.seq += 1

    def close(self) -> None:
        pass


def _stream_of(n: int, mtu: int) -> tuple[list[Frame], list[bytes]]:
    frames = [Frame(k / 40, SCHEMA, np.array([k, -k, 1.0])) for k in range(n)]
    sink = _Collect(mtu)
    with Ch10Writer(SCHEMA, sink, 40.0, date=dt.date(2026, 12, 12)) as writer:
        for frame in frames:
            writer.write(frame)
    return frames, sink.sent


def test_stream_decodes_and_counts_loss_and_duplicates() -> None:
    frames, sent = _stream_of(120, mtu=256)
    stream = Ch10UdpStream()
    got = []
    for k, d in enumerate(sent):
        if k == 50:
            continue  # one datagram lost
        got += stream.feed(d, "a")
        if k == 60:
            got += stream.feed(d, "a")  # and one repeated
    counters = stream.counters
    assert counters["missing"] == 1 and counters["duplicate"] == 1
    assert len(got) >= len(frames) - 1
    by_time = {f.t_s: f for f in frames}
    assert all(g.same_sample(by_time[g.t_s]) for g in got)


def test_a_late_joiner_starts_at_the_next_setup_record() -> None:
    _, sent = _stream_of(120, mtu=256)
    stream = Ch10UdpStream()
    got = [f for d in sent[5:] for f in stream.feed(d, "a")]  # joined after the first setup
    assert got and got[0].t_s == 1.0  # the second second, when the setup record came again
    assert stream.counters["no_setup"] > 0
    assert stream.feed(b"\x01\x00\x00\x00" + b"garbage" * 5, "a") == []
    assert stream.counters["bad_sync"] == 1


def test_a_flood_of_scattered_sequence_numbers_counts_datagrams_not_distance() -> None:
    # Issue 14: numbers half the 24-bit space apart each time made every datagram count as
    # 8 million lost ones. A jump beyond the window is counted once, as a restart.
    stream = Ch10UdpStream()
    n = 1000
    for k in range(n):
        seq = (k % 2) * (2**23 - 1) + k // 2
        stream.feed(struct.pack("<I", seq << 8 | 1), ("flood", 1))
    counters = stream.counters
    assert counters["missing"] == 0
    assert counters["restarts"] == n - 1 and counters["datagrams"] == n


def test_a_gap_within_the_window_counts_each_datagram_skipped() -> None:
    stream = Ch10UdpStream(reorder_window=100)
    for seq in (0, 1, 2, 10, 9, 11, 111, 300):  # 3..9 skipped (9 comes late), 12..110, a jump
        stream.feed(struct.pack("<I", seq << 8 | 1), "a")
    counters = stream.counters
    assert counters["missing"] == 7 + 99 and counters["restarts"] == 1
