"""The one registry from a file's kind (its suffix) to its reader and its writer.

Every command that reads a user's file (replay, identify) opens it here, with the one channel
map format (``channel_map``); every command that writes telemetry to a file (``sim --out``)
gets its writer here. A new file format is one ``FileKind`` in ``KINDS``: its reader gives a
``FrameTable`` (or streams frames), its writer takes frames one at a time.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from overplot.channels import Schema
from overplot.errors import DecodeError
from overplot.telemetry.ch10_reader import Ch10Reader
from overplot.telemetry.ch10_writer import Ch10Writer
from overplot.telemetry.channel_map import ChannelMap
from overplot.telemetry.frame import Frame
from overplot.telemetry.mat import MatWriter, read_mat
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
    stream: Callable[[Path, ChannelMap | None], Iterable[Frame]] | None = None


def _ch10_frames(path: Path, channel_map: ChannelMap | None) -> Iterable[Frame]:
    return Ch10Reader(path, channel_map=channel_map)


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
        lambda path, cmap: FrameTable.of(_ch10_frames(path, cmap), what=str(path)),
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


def open_frames(
    path: str | os.PathLike[str], channel_map: ChannelMap | None = None
) -> Iterable[Frame]:
    """The frames of a CSV, Parquet, MATLAB or Chapter 10 file, in time order.

    A table is read (and checked) at once; a Chapter 10 file as it is iterated.
    """
    kind = file_kind(path)
    if kind.stream is not None:
        return kind.stream(Path(path), channel_map)
    return kind.table(Path(path), channel_map).frames()


def read_table(path: str | os.PathLike[str], channel_map: ChannelMap | None = None) -> FrameTable:
    """The whole of a CSV, Parquet, MATLAB or Chapter 10 file (of one channel set) as a table."""
    return file_kind(path).table(Path(path), channel_map)


def open_writer(
    path: str | os.PathLike[str], schema: Schema, *, frame_rate_hz: float
) -> FrameWriter:
    """A writer of frames of ``schema`` to ``path``, chosen by its suffix (``frame_rate_hz``:
    the frames' rate, which a Chapter 10 file declares)."""
    return file_kind(path).writer(Path(path), schema, frame_rate_hz)
