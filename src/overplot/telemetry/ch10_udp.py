"""Chapter 10 over UDP: the UDP transfer header, Format 1, with segmented packets.

A datagram is a 32-bit transfer header (little-endian: bits 3-0 format = 1, bits 7-4 message
type, bits 31-8 a 24-bit UDP sequence number) followed by either whole Chapter 10 packets
(type 0) or, for a packet larger than one datagram, one segment of it (type 1), whose header
adds the packet's channel ID (bits 15-0) and channel sequence number (bits 23-16) and the
segment's byte offset in the packet (a second 32-bit word). IRIG 106 Chapter 10
(recorder data streaming); the layout agrees with irig106lib's ``irig106udp.h``.

``Ch10UdpStream`` is the receiver's decoder: it reassembles segments (in any order, with
bounded memory), hands whole packets to a ``Ch10Decoder`` per sender, and counts every datagram
it cannot use; ``feed`` never raises.
"""

from __future__ import annotations

import socket
import struct
from collections import Counter, OrderedDict
from collections.abc import Callable, Hashable, Iterator
from dataclasses import dataclass, field

from overplot.errors import DecodeError
from overplot.telemetry.ch10_decoder import Ch10Decoder
from overplot.telemetry.ch10_packet import MAX_PACKET_BYTES, parse_header, split_packets
from overplot.telemetry.continuity import SeqStep, sequence_step
from overplot.telemetry.frame import Frame

FORMAT_1 = 1
TYPE_FULL = 0
TYPE_SEGMENT = 1
FULL_HEADER_BYTES = 4
SEGMENT_HEADER = struct.Struct("<IHBxI")  # word 0; channel ID, channel sequence, reserved; offset
SEGMENT_HEADER_BYTES = SEGMENT_HEADER.size  # 12
UDP_SEQ_MODULUS = 1 << 24
DEFAULT_MTU_BYTES = 1472  # an Ethernet frame's UDP payload over IPv4 (1500 - 20 - 8)


def _word0(seq: int, message_type: int) -> int:
    return (seq % UDP_SEQ_MODULUS) << 8 | message_type << 4 | FORMAT_1


def datagrams(packet: bytes, first_seq: int, *, mtu_bytes: int = DEFAULT_MTU_BYTES) -> list[bytes]:
    """The datagrams that carry one packet: one whole-packet datagram when it fits in
    ``mtu_bytes`` (the UDP payload), else segments of it, numbered from ``first_seq``."""
    if len(packet) + FULL_HEADER_BYTES <= mtu_bytes:
        return [struct.pack("<I", _word0(first_seq, TYPE_FULL)) + packet]
    room = mtu_bytes - SEGMENT_HEADER_BYTES
    if room < 4:
        raise ValueError(f"an MTU of {mtu_bytes} bytes leaves no room for a segment")
    channel_id, sequence = struct.unpack_from("<H", packet, 2)[0], packet[13]
    return [
        SEGMENT_HEADER.pack(_word0(first_seq + k, TYPE_SEGMENT), channel_id, sequence, offset)
        + packet[offset : offset + room]
        for k, offset in enumerate(range(0, len(packet), room))
    ]


@dataclass(frozen=True)
class TransferHeader:
    """A decoded transfer header; the segment fields are None for whole packets."""

    seq: int
    message_type: int
    channel_id: int | None
    channel_sequence: int | None
    offset: int | None
    payload: bytes


def decode_transfer(buf: bytes) -> TransferHeader:
    """Decode the transfer header of one datagram.

    Raises
    ------
    DecodeError
        ``truncated``, ``bad_version`` (a format other than 1, named) or ``bad_kind``.
    """
    if len(buf) < FULL_HEADER_BYTES:
        raise DecodeError(
            f"datagram of {len(buf)} bytes has no transfer header", reason="truncated"
        )
    (word0,) = struct.unpack_from("<I", buf)
    fmt, kind, seq = word0 & 0xF, (word0 >> 4) & 0xF, word0 >> 8
    if fmt != FORMAT_1:
        raise DecodeError(
            f"UDP transfer header format {fmt}: only format 1 is supported", reason="bad_version"
        )
    if kind == TYPE_FULL:
        return TransferHeader(seq, kind, None, None, None, buf[FULL_HEADER_BYTES:])
    if kind == TYPE_SEGMENT:
        if len(buf) <= SEGMENT_HEADER_BYTES:
            raise DecodeError(
                f"segment datagram of {len(buf)} bytes carries no data", reason="truncated"
            )
        _, channel, channel_seq, offset = SEGMENT_HEADER.unpack_from(buf)
        return TransferHeader(seq, kind, channel, channel_seq, offset, buf[SEGMENT_HEADER_BYTES:])
    raise DecodeError(
        f"UDP transfer message type {kind}: 0 (whole packets) or 1 (segment)", reason="bad_kind"
    )


@dataclass
class _Partial:
    length: int | None = None
    parts: dict[int, bytes] = field(default_factory=dict)
    received: int = 0


class Reassembler:
    """Joins the segments of packets; at most ``max_partial`` packets are held at once (the
    least recently added is given up first, counted ``incomplete_packets``)."""

    def __init__(self, counters: Counter[str], *, max_partial: int = 8) -> None:
        self.counters = counters
        self._max = max_partial
        self._partial: OrderedDict[tuple[int, int], _Partial] = OrderedDict()

    def add(self, h: TransferHeader) -> bytes | None:
        """Add one segment; the whole packet when this segment completes it."""
        assert h.channel_id is not None and h.channel_sequence is not None and h.offset is not None
        key = (h.channel_id, h.channel_sequence)
        part = self._partial.get(key)
        if part is None:
            part = self._partial[key] = _Partial()
            if len(self._partial) > self._max:
                self._partial.popitem(last=False)
                self.counters["incomplete_packets"] += 1
        if h.offset in part.parts:
            self.counters["duplicate_segments"] += 1
            return None
        end = h.offset + len(h.payload)
        if h.offset == 0:
            try:
                part.length = parse_header(h.payload).packet_length
            except DecodeError as exc:
                self.counters[exc.reason] += 1
                del self._partial[key]
                return None
        too_long = part.received + len(h.payload) > MAX_PACKET_BYTES or end > MAX_PACKET_BYTES
        if too_long or (part.length is not None and end > part.length):
            self.counters["bad_segments"] += 1
            del self._partial[key]
            return None
        part.parts[h.offset] = h.payload
        part.received += len(h.payload)
        if part.length is None or part.received < part.length:
            return None
        del self._partial[key]
        joined = b"".join(part.parts[k] for k in sorted(part.parts))
        if len(joined) != part.length or sorted(part.parts) != _tiling(part.parts):
            self.counters["bad_segments"] += 1  # overlapping segments
            return None
        return joined


def _tiling(parts: dict[int, bytes]) -> list[int]:
    offsets, at = [], 0
    for k in sorted(parts):
        offsets.append(at)
        at += len(parts[k])
    return offsets


@dataclass
class _Sender:
    decoder: Ch10Decoder
    reassembler: Reassembler
    last_seq: int | None = None


class Ch10UdpStream:
    """Decode Chapter 10 UDP datagrams into frames, one ``Ch10Decoder`` per sender.

    Parameters
    ----------
    make_decoder
        Makes the decoder of a new sender (e.g. with a channel map or a setup record).
    max_senders
        Senders remembered (least recently heard forgotten first).
    reorder_window
        A UDP sequence number up to this many ahead of the last counts those skipped as
        ``missing``; further either way it is a jump (``restarts``, once), not a loss.
    """

    def __init__(
        self,
        make_decoder: Callable[[], Ch10Decoder] = Ch10Decoder,
        *,
        max_senders: int = 16,
        reorder_window: int = 1024,
    ) -> None:
        self._window = reorder_window
        self._own: Counter[str] = Counter()
        self._retired: Counter[str] = Counter()  # the decoders of forgotten senders
        self._make = make_decoder
        self._max_senders = max_senders
        self._senders: OrderedDict[Hashable, _Sender] = OrderedDict()

    @property
    def counters(self) -> Counter[str]:
        """This stream's counters and those of every sender's Chapter 10 decoder."""
        total = self._own + self._retired
        for state in self._senders.values():
            total.update(state.decoder.counters)
        return total

    def _sender(self, addr: Hashable) -> _Sender:
        state = self._senders.get(addr)
        if state is None:
            state = self._senders[addr] = _Sender(self._make(), Reassembler(self._own))
            if len(self._senders) > self._max_senders:
                _, gone = self._senders.popitem(last=False)
                self._retired.update(gone.decoder.counters)
                self._own["senders_forgotten"] += 1
        self._senders.move_to_end(addr)
        return state

    def feed(self, buf: bytes, addr: Hashable = None) -> list[Frame]:
        """The frames of one datagram from ``addr`` (none while a packet is incomplete)."""
        own = self._own
        own["datagrams"] += 1
        try:
            h = decode_transfer(buf)
        except DecodeError as exc:
            own[exc.reason] += 1
            return []
        state = self._sender(addr)
        kind, missing = SeqStep.NEXT, 0
        if state.last_seq is not None:
            kind, missing = sequence_step(
                h.seq, state.last_seq, modulus=UDP_SEQ_MODULUS, window=self._window
            )
            if kind is SeqStep.DUPLICATE:
                own["duplicate"] += 1
                return []
            own["missing"] += missing
            if kind is SeqStep.JUMP:
                own["restarts"] += 1
        if kind is not SeqStep.LATE:  # a late segment is still used, and moves nothing on
            state.last_seq = h.seq
        packets: Iterator[bytes] | list[bytes]
        if h.message_type == TYPE_SEGMENT:
            whole = state.reassembler.add(h)
            packets = [] if whole is None else [whole]
        else:
            packets = [h.payload]
        frames: list[Frame] = []
        for payload in packets:
            try:
                for packet in split_packets(payload):
                    frames += state.decoder.decode(packet)
            except DecodeError as exc:
                own[exc.reason] += 1
        return frames


class UdpSink:
    """Where ``Ch10Writer`` sends packets as Chapter 10 UDP datagrams (Format 1).

    Parameters
    ----------
    host, port
        The receiver.
    mtu_bytes
        The largest UDP payload to send, bytes; a larger packet goes as segments.
    """

    def __init__(self, host: str, port: int, *, mtu_bytes: int = DEFAULT_MTU_BYTES) -> None:
        self._target = (host, port)
        self._mtu = mtu_bytes
        self._seq = 0
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.datagrams_sent = 0
        self.periodic_setup = True  # a live receiver may join late: repeat the setup record

    def write_packet(self, packet: bytes) -> None:
        for datagram in datagrams(packet, self._seq, mtu_bytes=self._mtu):
            self._sock.sendto(datagram, self._target)
            self._seq += 1
            self.datagrams_sent += 1

    def close(self) -> None:
        self._sock.close()
