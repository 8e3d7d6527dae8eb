"""Crash-safe recording of a session.

A recording is a folder:

- ``frames.arrows`` — every frame in (Arrow IPC stream: ``t``, ``seq``, one float64 column
  per channel; a schema change mid-flight starts ``frames-2.arrows``, and so on);
- ``paired.arrows`` — every paired frame (``t``, ``maneuver``, ``bridged``, then
  ``flight.<channel>``, ``<source>.<channel>`` and ``rate.<surface>``);
- ``log.jsonl`` — one JSON object a line: the session's metadata and model cards, every
  operator action, every event, every maneuver (the entries of ``record.log``).

Rows are written as record batches at least once a second and the files flushed to the
operating system each time, so a writer killed with ``kill -9`` leaves everything up to its
last flush readable; the reader (``record.reader``) stops at a torn last batch or line.
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.ipc as ipc

from overplot.record.log import Entry, MetaEntry, entry_json
from overplot.telemetry.frame import Frame


class _Stream:
    """One Arrow IPC stream written in batches."""

    def __init__(self, path: Path, schema: pa.Schema) -> None:
        self.path = path
        self.schema = schema
        self._sink = pa.OSFile(str(path), "wb")
        self._writer = ipc.new_stream(self._sink, schema)
        self._rows: list[list[Any]] = [[] for _ in schema.names]

    def append(self, row: Sequence[Any]) -> None:
        for column, value in zip(self._rows, row, strict=True):
            column.append(value)

    def flush(self) -> None:
        if self._rows[0]:
            arrays = [
                pa.array(c, type=f.type) for c, f in zip(self._rows, self.schema, strict=True)
            ]
            self._writer.write_batch(pa.RecordBatch.from_arrays(arrays, schema=self.schema))
            self._rows = [[] for _ in self.schema.names]
        self._sink.flush()

    def close(self) -> None:
        self.flush()
        self._writer.close()
        self._sink.close()


class Recorder:
    """Writes a session as it happens. Call ``frame``, ``paired``, ``write``; ``flush`` runs by
    itself at least every ``flush_s`` seconds of wall time, and at ``close``."""

    def __init__(
        self,
        folder: str | Path,
        *,
        meta: MetaEntry,
        flush_s: float = 0.5,
    ) -> None:
        self.folder = Path(folder)
        if (self.folder / "log.jsonl").exists():  # a recording is never replaced
            raise FileExistsError(f"{self.folder} already holds a recording")
        self.folder.mkdir(parents=True, exist_ok=True)
        self.flush_s = flush_s
        self._frames: _Stream | None = None
        self._frame_names: tuple[str, ...] = ()
        self._segments = 0
        self._paired: _Stream | None = None
        self._paired_columns: list[tuple[str, str, str]] = []
        self._log = (self.folder / "log.jsonl").open("x", encoding="utf-8")
        self._last_flush = time.monotonic()
        self.write(meta)

    # -- writing ----------------------------------------------------------------------
    def frame(self, frame: Frame) -> None:
        if frame.schema.names != self._frame_names:
            if self._frames is not None:
                self._frames.close()
            self._segments += 1
            name = "frames.arrows" if self._segments == 1 else f"frames-{self._segments}.arrows"
            fields = [pa.field("t", pa.float64()), pa.field("seq", pa.int64())]
            fields += [pa.field(n, pa.float64()) for n in frame.schema.names]
            self._frames = _Stream(self.folder / name, pa.schema(fields))
            self._frame_names = frame.schema.names
        assert self._frames is not None
        self._frames.append([frame.t_s, frame.seq, *frame.values.tolist()])
        self._maybe_flush()

    def paired(
        self,
        paired: Any,
        *,
        flight: Sequence[str],
        predicted: Sequence[str],
        sources: Sequence[str],
        surfaces: Sequence[str],
    ) -> None:
        """One paired frame (``compare.session.PairedFrame``), in fixed columns: the measured
        ``flight`` channels, each source's ``predicted`` channels, the surface rates."""
        if self._paired is None:
            self._paired_columns = (
                [("flight", c, f"flight.{c}") for c in flight]
                + [(s, c, f"{s}.{c}") for s in sources for c in predicted]
                + [("rate", c, f"rate.{c}") for c in surfaces]
            )
            fields = [
                pa.field("t", pa.float64()),
                pa.field("maneuver", pa.int32()),
                pa.field("bridged", pa.bool_()),
            ]
            fields += [pa.field(name, pa.float64()) for _, _, name in self._paired_columns]
            self._paired = _Stream(self.folder / "paired.arrows", pa.schema(fields))
        row: list[Any] = [paired.t_s, paired.maneuver, paired.bridged]
        nan = float("nan")
        for group, channel, _ in self._paired_columns:
            if group == "flight":
                row.append(paired.flight.get(channel, nan))
            elif group == "rate":
                row.append(paired.rates_dps.get(channel, nan))
            else:
                row.append(paired.predicted.get(group, {}).get(channel, nan))
        self._paired.append(row)
        self._maybe_flush()

    def write(self, entry: Entry) -> None:
        """One entry of the log, a line."""
        self._log.write(json.dumps(entry_json(entry), allow_nan=True) + "\n")
        self._maybe_flush()

    def _maybe_flush(self) -> None:
        if time.monotonic() - self._last_flush >= self.flush_s:
            self.flush()

    def flush(self) -> None:
        for stream in (self._frames, self._paired):
            if stream is not None:
                stream.flush()
        self._log.flush()
        self._last_flush = time.monotonic()

    def close(self) -> None:
        for stream in (self._frames, self._paired):
            if stream is not None:
                stream.close()
        self._log.close()
