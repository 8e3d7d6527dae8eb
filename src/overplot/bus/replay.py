"""A session replayed from the bus (``overplot replay --bus URL --stream NAME --since TIME``):
the telemetry frames the engine took, read back from the stream's ``raw`` subject, as a file's
frames are read (``cli/replay.py`` runs both through the engine the same way).

The engine publishes on ``raw`` every frame it took from its pool as the overplot datagram
(``telemetry.datagram``, docs/datagram.md): the data datagram of each frame and, among them,
the schema announcement by the datagram's own rule (``datagram_sender.AnnouncingEncoder``: at
the first frame, at a change of channels, and every second). So the reader starts
``ANNOUNCE_LEAD_S`` before ``since`` to meet an announcement, takes the schemas it announces
(by id, as a UDP receiver does) and turns the data datagrams stamped by the bus at ``since``
or later into frames, up to ``until`` or, without it, to the end of what the stream holds.
The values travel as float32, as on the UDP datagram and in Chapter 10: a frame that came in
over either comes back exactly.
"""

from __future__ import annotations

import asyncio
from collections.abc import Iterator
from dataclasses import dataclass
from datetime import datetime, timedelta

from nats.errors import TimeoutError as NatsTimeout
from nats.js.api import ConsumerConfig, DeliverPolicy
from nats.js.errors import NotFoundError

from overplot.bus.link import BusLink
from overplot.bus.subjects import check_stream, stream_name, subject
from overplot.channels import Schema
from overplot.errors import DecodeError, OverplotError
from overplot.telemetry.datagram import SchemaAnnouncement, decode_datagram
from overplot.telemetry.frame import Frame
from overplot.telemetry.intake import InputReport

ANNOUNCE_LEAD_S = 2.0  # twice the datagram's announcement period: one is met before ``since``
IDLE_S = 2.0  # no message for this long: the stream holds nothing more in the range
UNKNOWN_SCHEMA = "unknown_schema"  # a data datagram before any announcement of its schema


class BusReplayError(OverplotError, ValueError):
    """A replay from the bus that cannot be done: no such stream, no frames in the range."""


@dataclass(frozen=True)
class BusSource:
    """A stream's telemetry from ``since`` (None: the oldest it holds) to ``until`` (None: its
    end as it is read), on the bus at ``url``."""

    url: str
    stream: str
    since: datetime | None = None
    until: datetime | None = None

    def __str__(self) -> str:
        span = f" from {self.since.isoformat()}" if self.since else ""
        span += f" to {self.until.isoformat()}" if self.until else ""
        return f"{self.url} stream {self.stream}{span}"


class BusFrames:
    """The frames read from the bus, with what could not be read (``input``), as a file's
    frames are given (``telemetry.sources.FileFrames``): ``check``, ``schema``, iteration."""

    def __init__(self, source: BusSource, frames: list[Frame], report: InputReport) -> None:
        self.source = source
        self.frames = frames
        self.input = report

    def check(self) -> None:
        """Refuse a range of the stream with no frame in it.

        Raises
        ------
        BusReplayError
            Naming the stream and the range.
        """
        if not self.frames:
            raise BusReplayError(f"{self.source}: no telemetry frame in the stream there")

    def schema(self) -> Schema | None:
        return self.frames[0].schema if self.frames else None

    def __iter__(self) -> Iterator[Frame]:
        return iter(self.frames)


def read_bus(source: BusSource) -> BusFrames:
    """The telemetry frames of ``source`` (see the module's docstring).

    Raises
    ------
    BusError
        When the bus does not answer.
    BusReplayError
        When it holds no such stream.
    """
    return asyncio.run(_read(source))


async def _read(source: BusSource) -> BusFrames:
    stream = check_stream(source.stream)
    link = BusLink(source.url, name=f"overplot-replay-{stream}", announce=lambda _line: None)
    client = await link.connect()
    try:
        js = client.jetstream()
        try:
            await js.stream_info(stream_name(stream))
        except NotFoundError:
            raise BusReplayError(
                f"the bus at {source.url} holds no stream {stream} ({stream_name(stream)})"
            ) from None
        if source.since is None:
            config = ConsumerConfig(deliver_policy=DeliverPolicy.ALL)
        else:
            start = source.since - timedelta(seconds=ANNOUNCE_LEAD_S)
            config = ConsumerConfig(
                deliver_policy=DeliverPolicy.BY_START_TIME, opt_start_time=start
            )
        sub = await js.subscribe(
            subject(stream, "raw"), stream=stream_name(stream), ordered_consumer=True,
            config=config,
        )  # fmt: skip
        schemas: dict[int, Schema] = {}
        frames: list[Frame] = []
        report = InputReport()
        while True:
            try:
                msg = await sub.next_msg(timeout=IDLE_S)
            except (TimeoutError, NatsTimeout):
                break
            meta = msg.metadata
            at = meta.timestamp
            if source.until is not None and at > source.until:
                break
            _take(msg.data, at >= source.since if source.since else True, schemas, frames, report)
            if meta.num_pending == 0:
                break
        await sub.unsubscribe()
        return BusFrames(source, frames, report)
    finally:
        await link.close()


def _take(
    data: bytes,
    in_range: bool,
    schemas: dict[int, Schema],
    frames: list[Frame],
    report: InputReport,
) -> None:
    """One ``raw`` message: a schema taken, a frame kept (in range), or a reason counted."""
    try:
        datagram = decode_datagram(data)
    except DecodeError as exc:
        if in_range:
            report.frames_read += 1
            report.rejected[exc.reason] += 1
        return
    if isinstance(datagram, SchemaAnnouncement):
        schemas[datagram.schema_id] = datagram.schema
        return
    if not in_range:
        return
    report.frames_read += 1
    schema = schemas.get(datagram.schema_id)
    if schema is None:
        report.rejected[UNKNOWN_SCHEMA] += 1
        report.first = report.first or f"at data datagram {datagram.seq}"
        return
    frames.append(Frame(datagram.t_s, schema, datagram.values, seq=datagram.seq))
