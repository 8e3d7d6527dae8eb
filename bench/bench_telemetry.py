"""Benchmark of telemetry decoding: 64-channel frames, overplot datagram and Chapter 10 PCM.

Each figure stands beside a baseline measured in the same run on the same bytes: for the
datagram, ``struct.unpack`` of the whole datagram into a float64 array (the obvious decode,
without any of the checks); for Chapter 10, a naive decode of the same packets word by word
in Python. Ours is the full path to ``Frame`` objects, checks included (schema, sequence,
time, non-finite values; sync, time stamps). Run: ``make bench``.
Targets (issue 5): >= 50,000 frames/s for the datagram, >= 10,000 frames/s for Chapter 10
PCM, on one core.
"""

from __future__ import annotations

import datetime as dt
import io
import platform
import struct

import numpy as np

from overplot.channels import Schema
from overplot.telemetry.ch10_decoder import Ch10Decoder
from overplot.telemetry.ch10_packet import TYPE_PCM1, parse_packet, split_packets
from overplot.telemetry.ch10_writer import Ch10Writer
from overplot.telemetry.datagram import DatagramEncoder
from overplot.telemetry.datagram_stream import DatagramStream
from overplot.telemetry.frame import Frame, float32_exact
from table import best_of

CHANNELS = 64
RATE_HZ = 40.0
DATAGRAM_FRAMES = 100_000
PCM_FRAMES = 40_000


def make_frames(n: int) -> tuple[Schema, list[Frame]]:
    schema = Schema.of(f"ch{k:02}_deg" for k in range(CHANNELS))
    values = float32_exact(np.random.default_rng(0).normal(size=(n, CHANNELS)))
    return schema, [Frame(k / RATE_HZ, schema, values[k].copy(), k) for k in range(n)]


def bench_datagram() -> tuple[float, float]:
    schema, frames = make_frames(DATAGRAM_FRAMES)
    encoder = DatagramEncoder(schema)
    datagrams = [encoder.encode(f) for f in frames]
    layout = struct.Struct(f"<4sBBHIId{CHANNELS}f")

    def ours() -> None:
        stream = DatagramStream()
        stream.feed(encoder.announcement, "sender")
        for d in datagrams:
            stream.feed(d, "sender")
        assert stream.counters["frames"] == DATAGRAM_FRAMES

    def baseline() -> None:
        for d in datagrams:
            fields = layout.unpack(d)
            np.array(fields[7:], dtype=np.float64)

    return DATAGRAM_FRAMES / best_of(3, ours), DATAGRAM_FRAMES / best_of(3, baseline)


def pcm_recording(frames_per_packet: int) -> bytes:
    schema, frames = make_frames(PCM_FRAMES)
    out = io.BytesIO()
    with Ch10Writer(
        schema, out, RATE_HZ, date=dt.date(2026, 12, 12), frames_per_packet=frames_per_packet
    ) as writer:
        for frame in frames:
            writer.write(frame)
    return out.getvalue()


def naive_pcm(recording: bytes) -> int:
    """Word by word in Python: each minor frame, each 32-bit word, struct.unpack."""
    count = 0
    record = 10 + 4 * (CHANNELS + 1)  # intra-packet header, sync, words
    for packet in split_packets(recording):
        if packet.header.data_type != TYPE_PCM1:
            continue
        data = bytes(packet.body[4:])
        for start in range(0, len(data), record):
            ipts = struct.unpack_from("<Q", data, start)[0]
            units = struct.unpack_from(f"<{2 * (CHANNELS + 1)}H", data, start + 10)
            if units[0] != 0xFE6B or units[1] != 0x2840:
                continue
            values = [
                struct.unpack(">f", struct.pack(">HH", units[2 + 2 * k], units[3 + 2 * k]))[0]
                for k in range(CHANNELS)
            ]
            Frame(ipts / 1e7, _SCHEMA, np.array(values), count)
            count += 1
    return count


_SCHEMA = make_frames(1)[0]


def bench_pcm(frames_per_packet: int) -> tuple[float, float]:
    recording = pcm_recording(frames_per_packet)

    def ours() -> None:
        decoder = Ch10Decoder()
        n = 0
        for packet in split_packets(recording):
            n += len(decoder.decode(packet))
        assert n == PCM_FRAMES

    def baseline() -> None:
        assert naive_pcm(recording) == PCM_FRAMES

    parse_packet(recording)  # warm imports
    return PCM_FRAMES / best_of(3, ours), PCM_FRAMES / best_of(1, baseline)


def main() -> None:
    rows = [("overplot datagram", "struct.unpack + np.array", *bench_datagram())]
    for per_packet in (4, 40):
        label = f"Chapter 10 PCM, {per_packet} frames/packet"
        rows.append((label, "naive per-word decode", *bench_pcm(per_packet)))
    print(f"64-channel frames; {platform.python_implementation()} {platform.python_version()}, "
          f"numpy {np.__version__}, {platform.machine()}")  # fmt: skip
    print()
    print("| decode (frames/s) | overplot | baseline | baseline is | ratio |")
    print("|---|---:|---:|---|---:|")
    for label, base_label, ours, base in rows:
        print(f"| {label} | {ours:,.0f} | {base:,.0f} | {base_label} | {ours / base:.2f}x |")


if __name__ == "__main__":
    main()
