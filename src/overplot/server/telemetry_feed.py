"""A ``TelemetryIn`` (``telemetry/sources.py``) into a live session's data pool: its UDP
receivers and its file, the one way ``serve`` (``run.DisplayServer``) and the bus's engine
(``bus_engine.run_engine``) open them.

``TelemetryFeed`` opens the file when made (a file that cannot be read is refused before
anything is bound or connected), the receivers with ``listen`` and plays the file with
``play`` (each caller when its own consumers are ready), and ``close`` ends both. Every
source's counters go to the session's ``TelemetryStats``.
"""

from __future__ import annotations

import asyncio
from collections import Counter
from collections.abc import Callable
from functools import partial

from overplot.errors import DecodeError
from overplot.pool import DataPool
from overplot.server.telemetry_stats import Source, TelemetryStats
from overplot.telemetry.ch10_decoder import Ch10Decoder
from overplot.telemetry.ch10_udp import Ch10UdpStream
from overplot.telemetry.datagram_stream import DatagramStream
from overplot.telemetry.frame import Frame
from overplot.telemetry.receiver import UdpReceiver, open_udp_receiver
from overplot.telemetry.replay import replay
from overplot.telemetry.sources import FileFrames, TelemetryIn


class TelemetryFeed:
    """The telemetry of ``source`` published into ``pool``, counted in ``stats``.

    Raises
    ------
    DecodeError
        When made, for a file to replay that cannot be read (``TelemetryIn.open_file``).
    """

    def __init__(self, source: TelemetryIn, pool: DataPool[Frame], stats: TelemetryStats) -> None:
        self.source = source
        self.pool = pool
        self.stats = stats
        self.file = source.open_file()
        self.receivers: dict[str, UdpReceiver] = {}
        self._play: asyncio.Task[None] | None = None

    async def listen(self) -> None:
        """Open the receivers ``source`` asks for (a port None: not that one), by name,
        ``udp`` and ``ch10-udp``, their counters in ``stats``."""
        source = self.source
        ch10 = partial(Ch10UdpStream, partial(Ch10Decoder, channel_map=source.channel_map))
        decoders: tuple[tuple[str, int | None, Callable[[], DatagramStream | Ch10UdpStream]], ...]
        decoders = (
            ("udp", source.udp_port, DatagramStream),
            ("ch10-udp", source.ch10_udp_port, ch10),
        )
        for name, port, decoder in decoders:
            if port is None:
                continue
            receiver = await open_udp_receiver(
                decoder(), self.pool.publish, host=source.host, port=port
            )
            self.receivers[name] = receiver
            address = "{}:{}".format(*receiver.local_address)
            self.stats.add_source(Source(name, address, _counters_of(receiver)))

    def listening(self) -> list[str]:
        """The lines saying where each receiver listens."""
        return [
            "telemetry {}: listening on {}:{}".format(name, *receiver.local_address)
            for name, receiver in self.receivers.items()
        ]

    def play(self, announce: Callable[[str], None], then: str) -> asyncio.Task[None] | None:
        """Start playing the file into the pool (None: no file), ``then`` said at its end."""
        if self.file is None:
            return None
        play = play_file(self.file, self.pool, self.stats, speed=self.source.replay_speed,
                         announce=announce, then=then)  # fmt: skip
        self._play = asyncio.create_task(play, name="overplot-replay")
        return self._play

    def close(self) -> None:
        """Stop the file's play and close the receivers."""
        if self._play is not None:
            self._play.cancel()
        for receiver in self.receivers.values():
            receiver.close()


async def play_file(
    frames: FileFrames,
    pool: DataPool[Frame],
    stats: TelemetryStats,
    *,
    speed: float,
    announce: Callable[[str], None],
    then: str = "the display keeps serving",
) -> None:
    """The file's frames into the pool, paced; then a line saying it has ended and ``then``
    (a file found unusable at its end, a streamed Chapter 10, is that line)."""
    played: Counter[str] = Counter()
    stats.add_source(
        Source("replay", str(frames.path), lambda: {**played, **frames.input.rejected})
    )
    try:
        async for frame in replay(frames, speed=speed):
            pool.publish(frame)
            played["frames"] += 1
    except DecodeError as exc:
        announce(f"replay of {frames.path} stopped: {exc}")
        return
    announce(f"replay of {frames.path} ended: {frames.input.describe()}; {then}")


def _counters_of(receiver: UdpReceiver) -> Callable[[], dict[str, int]]:
    def counters() -> dict[str, int]:
        return receiver.counters

    return counters
