"""The one registry from a file's kind (its suffix) to its reader and its writer.

Every command that reads a user's file (replay, identify, report, inspect, sim --inputs,
serve --replay) opens it here, with the one channel map format (``channel_map``); every
command that writes telemetry to a file (``sim --out``) gets its writer here. A new file
format is one ``FileKind`` in ``KINDS``: its reader gives a ``FrameTable`` (or streams
frames), its writer takes frames one at a time.

``TelemetryIn`` is where a live session's telemetry comes from (``serve`` and ``engine``):
the UDP streams and the file played as a stream, opened here as every other file is.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from overplot.channels import Schema
from overplot.errors import DecodeError
from overplot.telemetry.ch10_reader import Ch10Reader
from overplot.telemetry.ch10_writer import Ch10Writer
from overplot.telemetry.channel_map import ChannelMap
from overplot.telemetry.frame import Frame
from overplot.telemetry.intake import InputReport
from overplot.telemetry.mat import MatWriter, read_mat
from overplot.telemetry.resample import jitter_note, resample
from overplot.telemetry.tables import (
    CsvWriter,
    FrameTable,
    ParquetWriter,
    read_csv,
    read_parquet,
)


class FrameWriter(Protocol):
    """Where frames go, one at a time, until closed."""

    def write(self, frame: Frame) -> None: ...

    def close(self) -> None: ...


@dataclass(frozen=True)
class FileKind:
    """A file format: its name, its suffixes, how to read it and how to write it.

    ``stream`` reads frames one at a time (a Chapter 10 recording may be gigabytes); without
    it a file is read whole, as a table.
    """

    name: str
    suffixes: tuple[str, ...]
    table: Callable[[Path, ChannelMap | None], FrameTable]
    writer: Callable[[Path, Schema, float], FrameWriter]
    stream: Callable[[Path, ChannelMap | None], CountedFrames] | None = None


class CountedFrames(Protocol):
    """Frames read from a file one at a time, with what the reader rejected so far."""

    def __iter__(self) -> Iterator[Frame]: ...

    @property
    def input(self) -> InputReport: ...


class FlightFrames(CountedFrames, Protocol):
    """A flight's frames as the engine replays them, from a file (``FileFrames``) or from
    elsewhere (the bus): checked whole before anything is made of them, their channels known."""

    def check(self) -> None: ...

    def schema(self) -> Schema | None: ...


# A recorder's file carries channels overplot does not read (1553 buses, video, ...) beside
# the PCM and analog ones it does: those packets are counted and skipped, with a note, never
# a refusal of the whole file (issue 15: a Heim GSS-100's recordings).
def _ch10_frames(path: Path, channel_map: ChannelMap | None) -> CountedFrames:
    return Ch10Reader(path, channel_map=channel_map, skip_unsupported=True)


def _ch10_table(path: Path, channel_map: ChannelMap | None) -> FrameTable:
    reader = Ch10Reader(path, channel_map=channel_map, skip_unsupported=True)
    frames = list(reader)  # checked at the end (intake)
    return FrameTable.of(frames, what=str(path), report=reader.input)


KINDS: tuple[FileKind, ...] = (
    FileKind(
        "CSV",
        (".csv",),
        lambda path, cmap: read_csv(path, channel_map=cmap),
        lambda path, schema, _rate_hz: CsvWriter(path, schema),
    ),
    FileKind(
        "Parquet",
        (".parquet", ".pq"),
        lambda path, cmap: read_parquet(path, channel_map=cmap),
        lambda path, schema, _rate_hz: ParquetWriter(path, schema),
    ),
    FileKind(
        "MATLAB",
        (".mat",),
        lambda path, cmap: read_mat(path, channel_map=cmap),
        lambda path, schema, _rate_hz: MatWriter(path, schema),
    ),
    FileKind(
        "Chapter 10",
        (".ch10", ".c10"),
        _ch10_table,
        lambda path, schema, rate_hz: Ch10Writer(schema, path, rate_hz),
        stream=_ch10_frames,
    ),
)

KNOWN_KINDS = ", ".join(f"{k.name} ({', '.join(k.suffixes)})" for k in KINDS)
"""For help texts and messages: ``CSV (.csv), Parquet (.parquet, .pq), ...``."""


def file_kind(path: str | os.PathLike[str]) -> FileKind:
    """The kind of file ``path`` is, by its suffix.

    Raises
    ------
    DecodeError
        (reason ``unsupported``) for an unknown suffix, listing the kinds known.
    """
    suffix = Path(path).suffix.lower()
    for kind in KINDS:
        if suffix in kind.suffixes:
            return kind
    raise DecodeError(
        f"{path}: unknown file kind {suffix or '(no suffix)'!r}; the kinds known: {KNOWN_KINDS}",
        reason="unsupported",
    )


class FileFrames:
    """The frames of a file, in time order, with what its reader rejected (``input``).

    A table is read (and checked: ``intake``) at once; a stream as it is iterated, checked
    at its end, its ``input`` growing as it goes.
    """

    def __init__(self, path: Path, kind: FileKind, channel_map: ChannelMap | None) -> None:
        self.path, self._kind, self._map = path, kind, channel_map
        self._table = None if kind.stream is not None else kind.table(path, channel_map)
        if self._table is not None and (note := jitter_note(self._table.t_s)) is not None:
            self._table.input.notes.append(note)  # the engine interpolates itself (resample)
        self._stream: CountedFrames | None = None

    @property
    def input(self) -> InputReport:
        if self._table is not None:
            return self._table.input
        return self._stream.input if self._stream is not None else InputReport()

    def check(self) -> None:
        """Refuse now, before anything is made of it, a file that is empty or mostly
        unusable (``intake``): a table was checked as it was read; a stream is read through
        once to see.

        Raises
        ------
        DecodeError
            Reason ``empty`` or ``mostly_rejected``, as when iterating would at the end.
        """
        if self._table is None:
            assert self._kind.stream is not None
            for _ in self._kind.stream(self.path, self._map):
                pass

    def schema(self) -> Schema | None:
        """The channels of the file's first frame (None for a file without one)."""
        if self._table is not None:
            return self._table.schema
        assert self._kind.stream is not None
        first = next(iter(self._kind.stream(self.path, self._map)), None)
        return first.schema if first is not None else None

    def __iter__(self) -> Iterator[Frame]:
        if self._table is not None:
            yield from self._table.frames()
            return
        assert self._kind.stream is not None
        self._stream = self._kind.stream(self.path, self._map)
        yield from self._stream


def open_frames(path: str | os.PathLike[str], channel_map: ChannelMap | None = None) -> FileFrames:
    """The frames of a CSV, Parquet, MATLAB or Chapter 10 file, in time order, with what the
    reader rejected (``FileFrames.input``).

    Raises
    ------
    DecodeError
        For a file of no frames, or mostly of frames out of time order (``intake``); a
        streamed file when its iteration ends.
    """
    return FileFrames(Path(path), file_kind(path), channel_map)


@dataclass(frozen=True)
class TelemetryIn:
    """The telemetry of a live session, as ``serve`` and ``engine`` take it from their flags.

    ``udp_port`` (overplot datagrams) and ``ch10_udp_port`` (Chapter 10 over UDP) are
    received on ``host`` (0: any free port; None: not at all); ``replay_path`` is a file
    played as the stream at ``replay_speed`` times real time (0: at once); ``channel_map``
    names the file's parameters and the Chapter 10 stream's TMATS measurements.
    """

    host: str = "127.0.0.1"
    udp_port: int | None = None
    ch10_udp_port: int | None = None
    channel_map: ChannelMap | None = None
    replay_path: Path | None = None
    replay_speed: float = 1.0

    @property
    def opens_nothing(self) -> bool:
        """No receiver and no file: the display is fed some other way."""
        return self.udp_port is None and self.ch10_udp_port is None and self.replay_path is None

    def open_file(self) -> FileFrames | None:
        """The file to replay, opened (None: none), before anything is bound or connected.

        Raises
        ------
        DecodeError
            As ``open_frames``.
        """
        if self.replay_path is None:
            return None
        return open_frames(self.replay_path, self.channel_map)


NO_TELEMETRY = TelemetryIn()  # no receivers, no file: a display fed otherwise (the demo, the bus)


def read_table(
    path: str | os.PathLike[str],
    channel_map: ChannelMap | None = None,
    *,
    as_recorded: bool = False,
) -> FrameTable:
    """The whole of a CSV, Parquet, MATLAB or Chapter 10 file (of one channel set) as a table,
    on a uniform time base if its clock jitters within a few percent (``resample``), or
    ``as_recorded`` (what ``inspect`` shows: the clock as it is)."""
    table = file_kind(path).table(Path(path), channel_map)
    return table if as_recorded else resample(table)


def open_writer(
    path: str | os.PathLike[str], schema: Schema, *, frame_rate_hz: float
) -> FrameWriter:
    """A writer of frames of ``schema`` to ``path``, chosen by its suffix (``frame_rate_hz``:
    the frames' rate, which a Chapter 10 file declares)."""
    return file_kind(path).writer(Path(path), schema, frame_rate_hz)
