"""``AnnouncingEncoder``, the datagram's rule of when to announce the schema (docs/datagram.md),
for any carrier (UDP, the bus's ``raw`` subject): read back by the UDP receiver's own stream
decoder, the frames come back, a change of channels included, and the announcements are the
first frame, the change, and once a second of source time."""

from __future__ import annotations

import numpy as np

from overplot.channels import Schema
from overplot.telemetry.datagram import SchemaAnnouncement, decode_datagram
from overplot.telemetry.datagram_sender import AnnouncingEncoder
from overplot.telemetry.datagram_stream import DatagramStream
from overplot.telemetry.frame import Frame, float32_exact

FIRST = Schema(("alpha_deg", "q_dps"))
SECOND = Schema(("alpha_deg", "q_dps", "nz_g"))


def _frames() -> list[Frame]:
    """2.5 s at 40 Hz of FIRST, then 1.5 s of SECOND (float32-exact, as the datagram
    carries)."""
    rng = np.random.default_rng(17)
    out = []
    for k in range(160):
        schema = FIRST if k < 100 else SECOND
        values = float32_exact(rng.normal(size=len(schema.names)))
        out.append(Frame(k * 0.025, schema, values))
    return out


def test_the_frames_come_back_through_the_stream_decoder() -> None:
    frames = _frames()
    encoder = AnnouncingEncoder(clock=lambda: 0.0)  # the wall clock stands still: source time
    datagrams = [d for frame in frames for d in encoder.encode(frame)]
    stream = DatagramStream()
    decoded = [f for d in datagrams for f in stream.feed(d, "engine")]
    assert len(decoded) == len(frames)
    assert all(a.same_sample(b) for a, b in zip(decoded, frames, strict=True))
    announced_at = [
        i for i, d in enumerate(datagrams) if isinstance(decode_datagram(d), SchemaAnnouncement)
    ]
    # at the first frame, every 40 frames (1 s of source time), and at the change (100)
    frame_of = [i - k for k, i in enumerate(announced_at)]
    assert frame_of == [0, 40, 80, 100, 140]
    # one sender's numbering, on across the change: the stream decoder dropped nothing
    assert [f.seq for f in decoded] == list(range(len(frames)))
    assert stream.counters["out_of_order"] == 0 and stream.counters["missing"] == 0
