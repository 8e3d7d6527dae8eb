"""Send frames as overplot datagrams over UDP (the simulator's ``--udp HOST:PORT``).

A plain blocking socket: sending a datagram never waits on the receiver, so a synchronous
simulator loop can call ``send`` at 40 Hz without an event loop. ``AnnouncingEncoder`` is the
rule of when to announce the schema, for any carrier of datagrams (UDP here, the bus's
``raw`` subject).
"""

from __future__ import annotations

import socket
import time
from collections.abc import Callable

from overplot.channels import Schema
from overplot.telemetry.closing import Closing
from overplot.telemetry.datagram import DatagramEncoder
from overplot.telemetry.frame import Frame


class AnnouncingEncoder:
    """The datagrams of a stream of frames: each frame's data datagram, preceded by the
    schema announcement before the first frame, at a change of schema, and whenever a second
    has passed on the wall clock or in source time since the last announcement, whichever
    comes first (so a late receiver waits at most a second, live or in a fast replay). The
    sequence numbers run on across a change of channels, as one sender's.

    Parameters
    ----------
    announce_interval_s
        Seconds between announcements, s.
    clock
        Monotonic wall time, s (injectable for tests).
    """

    def __init__(
        self, *, announce_interval_s: float = 1.0, clock: Callable[[], float] = time.monotonic
    ) -> None:
        self._encoder: DatagramEncoder | None = None
        self._encoded = 0
        self._interval = announce_interval_s
        self._clock = clock
        self._announced_wall = float("-inf")
        self._announced_source = float("-inf")

    def announcement(self, schema: Schema, source_t_s: float | None = None) -> bytes:
        """The announcement of ``schema`` (its encoder made if new), counted as sent now."""
        if self._encoder is None or self._encoder.schema.names != schema.names:
            self._encoder = DatagramEncoder(schema, first_seq=self._encoded)
        self._announced_wall = self._clock()
        if source_t_s is not None:
            self._announced_source = source_t_s
        return self._encoder.announcement

    def encode(self, frame: Frame) -> list[bytes]:
        """The datagrams to send for ``frame``: the announcement when due, then its data."""
        out = []
        if (
            self._encoder is None
            or self._encoder.schema.names != frame.schema.names
            or self._clock() - self._announced_wall >= self._interval
            or abs(frame.t_s - self._announced_source) >= self._interval
        ):
            out.append(self.announcement(frame.schema, frame.t_s))
        assert self._encoder is not None
        out.append(self._encoder.encode(frame))
        self._encoded += 1
        return out


class DatagramSender(Closing):
    """Send frames of ``schema`` to ``host:port``, announcing the schema as it goes (the rule:
    ``AnnouncingEncoder``).

    Parameters
    ----------
    schema
        The channels of every frame.
    host, port
        Where to send.
    announce_interval_s
        Seconds between announcements, s.
    clock
        Monotonic wall time, s (injectable for tests).
    """

    def __init__(
        self,
        schema: Schema,
        host: str,
        port: int,
        *,
        announce_interval_s: float = 1.0,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.schema = schema
        self._encoder = AnnouncingEncoder(announce_interval_s=announce_interval_s, clock=clock)
        self._target = (host, port)
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sent = 0

    def announce(self, source_t_s: float | None = None) -> None:
        """Send the schema announcement now."""
        self._sock.sendto(self._encoder.announcement(self.schema, source_t_s), self._target)

    def send(self, frame: Frame) -> None:
        """Send one frame (announcing the schema first when it is due)."""
        for datagram in self._encoder.encode(frame):
            self._sock.sendto(datagram, self._target)
        self.sent += 1

    def close(self) -> None:
        """Close the socket."""
        self._sock.close()
