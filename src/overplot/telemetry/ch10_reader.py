"""Read a Chapter 10 recording (``.ch10``/``.c10``) as frames.

The packets are read one at a time (a recording may be gigabytes), checked, and decoded by
``Ch10Decoder``; a packet outside the supported subset stops the reading with a message
naming what it met and where, unless ``skip_unsupported`` asks to count and skip it. Frames
out of time order are dropped and counted, and a file mostly of them refused, as for every
file kind (``intake``).
"""

from __future__ import annotations

import os
from collections import Counter
from collections.abc import Iterator
from typing import BinaryIO

from overplot.errors import DecodeError
from overplot.telemetry.ch10_decoder import Ch10Decoder
from overplot.telemetry.ch10_packet import read_packets
from overplot.telemetry.channel_map import ChannelMap
from overplot.telemetry.frame import Frame
from overplot.telemetry.intake import TIME_NOT_INCREASING, InputReport

REJECTED = (TIME_NOT_INCREASING, "pcm_sync_errors")
"""The decoder's counters of frames it dropped: a file's rejected frames."""
SKIPPED = ("unsupported_skipped", "undescribed_skipped")
"""The decoder's counters of packets it skipped (``skip_unsupported``): a note, not a loss."""


class Ch10Reader:
    """The frames of a recording, in packet order (each channel's frames in time order).

    Parameters
    ----------
    source
        A path, or a binary stream positioned at the first packet.
    channel_map, setup, skip_unsupported
        As ``Ch10Decoder``.

    Raises (while iterating)
    ------------------------
    DecodeError
        For a damaged or unsupported packet; the message gives its byte offset.
    """

    def __init__(
        self,
        source: str | os.PathLike[str] | BinaryIO,
        *,
        channel_map: ChannelMap | None = None,
        setup: bytes | str | None = None,
        skip_unsupported: bool = False,
    ) -> None:
        self._source = source
        self._what = str(source) if isinstance(source, str | os.PathLike) else "the recording"
        self._first: str | None = None
        self.decoder = Ch10Decoder(
            channel_map=channel_map, setup=setup, skip_unsupported=skip_unsupported
        )

    @property
    def counters(self) -> Counter[str]:
        """Frames decoded and packets skipped or dropped, by reason."""
        return self.decoder.counters

    @property
    def tmats_notes(self) -> list[str]:
        """What the setup records held that was tolerated with a note (``Ch10Decoder``)."""
        return self.decoder.tmats_notes

    @property
    def input(self) -> InputReport:
        """The frames read and those rejected so far, by reason (``intake``)."""
        counters = self.decoder.counters
        rejected = Counter({r: counters[r] for r in REJECTED if counters[r]})
        skipped = sum(counters[r] for r in SKIPPED)
        notes = list(self.decoder.tmats_notes)
        if skipped:
            notes.append(
                f"{skipped} packets of channels overplot does not read (MIL-STD-1553, video, "
                "a setup record's undescribed channel...) skipped; `overplot inspect` lists them"
            )
        frames_read = counters["frames"] + sum(rejected.values())
        return InputReport(frames_read, rejected, self._first, notes)

    def __iter__(self) -> Iterator[Frame]:
        """The frames; at the end, the file is refused if it held none or most were rejected
        (``InputReport.check``)."""
        if isinstance(self._source, str | os.PathLike):
            with open(self._source, "rb") as stream:
                yield from self._frames(stream)
        else:
            yield from self._frames(self._source)
        self.input.check(self._what)

    def _frames(self, stream: BinaryIO) -> Iterator[Frame]:
        counters = self.decoder.counters
        for offset, packet in read_packets(stream):
            before = sum(counters[r] for r in REJECTED) if self._first is None else 0
            try:
                frames = self.decoder.decode(packet)
            except DecodeError as exc:
                raise DecodeError(f"packet at byte {offset}: {exc}", reason=exc.reason) from None
            if self._first is None and sum(counters[r] for r in REJECTED) > before:
                self._first = f"in the packet at byte {offset}"
            yield from frames


def read_ch10(
    source: str | os.PathLike[str] | BinaryIO,
    *,
    channel_map: ChannelMap | None = None,
    skip_unsupported: bool = False,
) -> list[Frame]:
    """Every frame of a recording (see ``Ch10Reader`` to stream them instead)."""
    return list(Ch10Reader(source, channel_map=channel_map, skip_unsupported=skip_unsupported))
