"""CSV and Parquet files of frames: a time column and one column per channel; and the
``FrameTable`` every file reader gives (``mat`` reads MATLAB files into one too).

Reading checks the names (channel names, or parameters mapped by a channel map), finds the
time parameter (``t`` in seconds, or the map's ``[time]``) and keeps the rows whose time is
finite and later than the last kept, counting the others (``intake``: the one policy of
every file kind). Writing takes frames one at a time (the simulator's ``--out``). Values
are written exactly: CSV holds each float64 as its shortest repr (which pyarrow reads back to
the same bits), Parquet as float64 (or float32, on request, for values that are float32
already, as telemetry is). Which reader a file needs is ``sources``' business (by suffix).
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, TextIO

import numpy as np
import pyarrow as pa
import pyarrow.csv as pa_csv
import pyarrow.parquet as pq
from numpy.typing import NDArray

from overplot.channels import Schema
from overplot.errors import DecodeError
from overplot.telemetry.channel_map import DEFAULT_TIME, ChannelMap, direct_binding
from overplot.telemetry.closing import Closing
from overplot.telemetry.frame import Frame
from overplot.telemetry.intake import InputReport, in_time_order

TIME_COLUMN = DEFAULT_TIME.parameter
"""The time column overplot writes (source time, s)."""


@dataclass(frozen=True)
class FrameTable:
    """Frames as columns: ``t_s`` (n,), s, and ``values`` (n, len(schema)) in channel units."""

    schema: Schema
    t_s: NDArray[np.float64]
    values: NDArray[np.float64]
    input: InputReport = field(default_factory=InputReport, compare=False)
    """What the reader kept and rejected (``intake``)."""

    def __len__(self) -> int:
        return int(self.t_s.shape[0])

    def frames(self) -> Iterator[Frame]:
        """The rows as frames, in time order."""
        for i in range(self.t_s.shape[0]):
            yield Frame(float(self.t_s[i]), self.schema, self.values[i].copy())

    def channel(self, name: str) -> NDArray[np.float64]:
        """One channel's values, in its unit (a view)."""
        return self.values[:, self.schema.index(name)]

    @classmethod
    def of(
        cls, frames: Iterable[Frame], *, what: str, report: InputReport | None = None
    ) -> FrameTable:
        """The table of frames of one schema (``what`` names their source in messages;
        ``report``, what their reader rejected)."""
        rows = list(frames)
        if not rows:
            raise DecodeError(f"{what}: no frames", reason="malformed")
        schema = rows[0].schema
        other = next((f for f in rows if f.schema != schema), None)
        if other is not None:
            raise DecodeError(
                f"{what}: frames of two channel sets ({', '.join(schema.names)}; "
                f"{', '.join(other.schema.names)}); a table holds one",
                reason="unsupported",
            )
        t_s = np.array([f.t_s for f in rows], dtype=np.float64)
        values = np.array([f.values for f in rows], dtype=np.float64)
        return cls(schema, t_s, values, report or InputReport(len(rows)))


ColumnReader = Callable[[list[str]], Mapping[str, NDArray[np.float64]]]
"""Reads the named columns of a file, as float64 vectors of one length."""


def frame_table(
    what: str, names: Sequence[str], read: ColumnReader, channel_map: ChannelMap | None
) -> FrameTable:
    """The table of a file whose parameters are ``names`` (``what`` names the file).

    Only the time and the mapped columns are read (``read``): what a channel map leaves out
    is neither read nor converted. Without a map every parameter but ``t`` must be a channel.

    Raises
    ------
    DecodeError
        Naming the file and the parameter or row at fault.
    """
    time = channel_map.time if channel_map else DEFAULT_TIME
    if time.parameter not in names:
        hint = (
            f"the channel map {channel_map.source} names it in [time]"
            if channel_map
            else "a channel map's [time] names another (docs/channel-maps.md)"
        )
        raise DecodeError(
            f"{what}: no time parameter {time.parameter!r} ({time.unit}); {hint}",
            reason="malformed",
        )
    duplicated = sorted({n for n in names if list(names).count(n) > 1})
    if duplicated:
        raise DecodeError(f"{what}: column {duplicated[0]!r} appears twice", reason="malformed")
    parameters = [n for n in names if n != time.parameter]
    binding = (
        channel_map.bind(parameters, what=what)
        if channel_map
        else direct_binding(parameters, what=what)
    )
    used = sorted(set(binding.columns.tolist()))
    columns = read([time.parameter, *(parameters[j] for j in used)])
    raw_t = columns[time.parameter]
    keep, rejected = in_time_order(raw_t)  # the one policy of every file kind (intake)
    report = InputReport(int(raw_t.shape[0]), rejected)
    if rejected:
        row = int(np.argmin(keep))
        report.first = f"data row {row + 1}, {time.parameter} = {float(raw_t[row])!r} {time.unit}"
    report.check(what)
    raw = np.empty((int(keep.sum()), len(parameters)), dtype=np.float64)
    for j in used:
        raw[:, j] = columns[parameters[j]][keep]
    return FrameTable(binding.schema, time.to_s(raw_t[keep]), binding.apply(raw), report)


def _comment_lines(path: Path) -> int:
    """How many lines starting with ``#`` come before a CSV file's header row."""
    count = 0
    with open(path, encoding="utf-8") as text:
        for line in text:
            if not line.lstrip().startswith("#"):
                break
            count += 1
    return count


def _column(table: pa.Table, name: str, path: Path) -> NDArray[np.float64]:
    column = table.column(name)
    if not (pa.types.is_floating(column.type) or pa.types.is_integer(column.type)):
        raise DecodeError(
            f"{path}: column {name!r} is {column.type}, expected numbers", reason="malformed"
        )
    values = column.to_numpy(zero_copy_only=False)
    return np.asarray(values, dtype=np.float64)  # nulls (empty cells, "nan") become NaN


def _arrow_table(
    path: Path,
    names: Callable[[], list[str]],
    read: Callable[[list[str]], pa.Table],
    channel_map: ChannelMap | None,
) -> FrameTable:
    try:
        header = names()
    except (OSError, UnicodeDecodeError, csv.Error, pa.ArrowException) as exc:
        raise DecodeError(f"{path}: {exc}", reason="malformed") from None

    def columns(wanted: list[str]) -> dict[str, NDArray[np.float64]]:
        try:
            table = read(wanted)
        except (OSError, UnicodeDecodeError, pa.ArrowException) as exc:
            raise DecodeError(f"{path}: {exc}", reason="malformed") from None
        return {name: _column(table, name, path) for name in wanted}

    return frame_table(str(path), header, columns, channel_map)


def csv_parameters(path: str | os.PathLike[str]) -> list[str]:
    """A CSV file's header row: its parameters' names, in order (``#`` lines skipped)."""
    skip = _comment_lines(Path(path))
    with open(path, newline="", encoding="utf-8") as text:
        rows = csv.reader(text)
        for _ in range(skip):
            next(rows)
        return next(rows, [])


def read_csv(path: str | os.PathLike[str], *, channel_map: ChannelMap | None = None) -> FrameTable:
    """A CSV file of frames: ``#`` comment lines, a header row of names, then numbers (an
    empty cell or ``nan`` is a missing sample)."""
    path = Path(path)

    def names() -> list[str]:
        return csv_parameters(path)

    def read(columns: list[str]) -> pa.Table:
        return pa_csv.read_csv(
            path,
            read_options=pa_csv.ReadOptions(skip_rows=_comment_lines(path)),
            convert_options=pa_csv.ConvertOptions(
                column_types={n: pa.float64() for n in columns}, include_columns=columns
            ),
        )

    return _arrow_table(path, names, read, channel_map)


def read_parquet(
    path: str | os.PathLike[str], *, channel_map: ChannelMap | None = None
) -> FrameTable:
    """A Parquet file of frames, one column per parameter."""
    path = Path(path)
    return _arrow_table(
        path,
        lambda: list(pq.read_schema(path).names),
        lambda columns: pq.read_table(path, columns=columns),
        channel_map,
    )


class CsvWriter(Closing):
    """Write frames of ``schema`` to a CSV file: a header ``t,<channels>``, then a row per
    frame, each number its shortest exact repr (NaN as ``nan``)."""

    def __init__(self, target: str | os.PathLike[str] | TextIO, schema: Schema) -> None:
        self.schema = schema
        if isinstance(target, str | os.PathLike):
            self._stream: TextIO = open(target, "w", newline="", encoding="utf-8")  # noqa: SIM115
            self._owned = True
        else:
            self._stream, self._owned = target, False
        self._stream.write(",".join((TIME_COLUMN, *schema.names)) + "\n")
        self._last_t: float | None = None

    def write(self, frame: Frame) -> None:
        check_frame(frame, self.schema, self._last_t)
        self._last_t = frame.t_s
        self._stream.write(",".join(map(repr, (frame.t_s, *frame.values.tolist()))) + "\n")

    def close(self) -> None:
        if self._owned:
            self._stream.close()
        else:
            self._stream.flush()


class ParquetWriter(Closing):
    """Write frames of ``schema`` to a Parquet file, ``row_group_frames`` frames a row group.

    ``values_dtype="float32"`` halves the file for values that are float32 already (the
    telemetry's resolution); a float64 value would be rounded, so the default is float64.
    """

    def __init__(
        self,
        target: str | os.PathLike[str] | io.BufferedIOBase,
        schema: Schema,
        *,
        row_group_frames: int = 4096,
        values_dtype: Literal["float64", "float32"] = "float64",
    ) -> None:
        self.schema = schema
        value_type = pa.float32() if values_dtype == "float32" else pa.float64()
        fields = [pa.field(TIME_COLUMN, pa.float64())] + [pa.field(n, value_type) for n in schema]
        self._arrow_schema = pa.schema(fields)
        self._writer = pq.ParquetWriter(target, self._arrow_schema)
        self._dtype = np.float32 if values_dtype == "float32" else np.float64
        self._rows = row_group_frames
        self._t: list[float] = []
        self._values: list[NDArray[np.float64]] = []
        self._last_t: float | None = None

    def write(self, frame: Frame) -> None:
        check_frame(frame, self.schema, self._last_t)
        self._last_t = frame.t_s
        self._t.append(frame.t_s)
        self._values.append(frame.values)
        if len(self._t) >= self._rows:
            self._flush()

    def _flush(self) -> None:
        if not self._t:
            return
        values = np.array(self._values, dtype=self._dtype)
        columns = [pa.array(np.array(self._t))] + [
            pa.array(values[:, j]) for j in range(values.shape[1])
        ]
        self._writer.write_table(pa.Table.from_arrays(columns, schema=self._arrow_schema))
        self._t, self._values = [], []

    def close(self) -> None:
        self._flush()
        self._writer.close()


def check_frame(frame: Frame, schema: Schema, last_t: float | None) -> None:
    """A writer's check: the frame is of its schema and later than the last."""
    if frame.schema.names != schema.names:
        raise ValueError(
            f"frame schema {list(frame.schema.names)} is not the writer's {list(schema.names)}"
        )
    if last_t is not None and not frame.t_s > last_t:
        raise ValueError(f"frame time {frame.t_s} s is not later than the last, {last_t} s")
