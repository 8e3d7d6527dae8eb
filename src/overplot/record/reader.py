"""Reading a recording back, complete or cut short by a killed writer (up to its last flush).

A file cut anywhere reads back to its last whole batch (or line). Its log may then name a
maneuver whose frames are gone, wholly or in part: ``Recording.cut_short`` says what is
missing, so that every command on the recording prints what it can and names what it cannot.

The log is parsed here, once, into the typed entries of ``record.log``: the hard copies and
identification read maneuvers, events and trims from ``Recording``, never from JSON.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TypeVar

import numpy as np
import pyarrow as pa
import pyarrow.ipc as ipc

from overplot.errors import RecordingError
from overplot.record.log import (
    Entry,
    EventEntry,
    InitializeEntry,
    ManeuverEntry,
    MarkerEntry,
    MetaEntry,
    SessionEntry,
    parse_entry,
)

E = TypeVar("E", bound=Entry)


def _read_stream(path: Path) -> pa.Table | None:
    """Every whole batch of a stream; a torn last batch (a killed writer) is left out."""
    batches = []
    try:
        with pa.OSFile(str(path), "rb") as source:
            reader = ipc.open_stream(source)
            schema = reader.schema
            while True:
                try:
                    batches.append(reader.read_next_batch())
                except StopIteration:
                    break
    except (pa.ArrowInvalid, OSError):
        if not batches:
            return None
    return (
        pa.Table.from_batches(batches, schema=schema)
        if batches
        else pa.table({n: pa.array([], type=schema.field(n).type) for n in schema.names})
    )


def _columns(table: pa.Table | None) -> dict[str, np.ndarray]:
    if table is None:
        return {}
    return {n: table.column(n).to_numpy(zero_copy_only=False) for n in table.column_names}


def read_log(path: Path) -> list[Entry]:
    """The entries of a ``log.jsonl``. A last line without its newline that does not parse
    was torn by a killed writer and is left out; any other line that is not an entry is a
    ``RecordingError`` naming the file and the line."""
    text = path.read_text(encoding="utf-8")
    lines = text.split("\n")  # the last item is "" after a whole last line, else the torn one
    entries: list[Entry] = []
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        last = number == len(lines)
        try:
            data = json.loads(line)
        except json.JSONDecodeError as exc:
            if last:
                break
            raise RecordingError(f"{path}, line {number}: not JSON ({exc})") from None
        try:
            entries.append(parse_entry(data))
        except ValueError as exc:
            raise RecordingError(f"{path}, line {number}: {exc}") from None
    return entries


@dataclass(frozen=True)
class Recording:
    """A recording read back: columns as numpy arrays, the log as typed entries."""

    folder: Path
    frames: Mapping[str, np.ndarray] = field(default_factory=dict)
    paired: Mapping[str, np.ndarray] = field(default_factory=dict)
    log: tuple[Entry, ...] = ()

    def entries(self, kind: type[E]) -> list[E]:
        return [e for e in self.log if isinstance(e, kind)]

    @property
    def meta(self) -> MetaEntry:
        metas = self.entries(MetaEntry)
        return metas[0] if metas else MetaEntry()

    @property
    def session(self) -> SessionEntry | None:
        """The last session (its model cards): None when the log holds none."""
        sessions = self.entries(SessionEntry)
        return sessions[-1] if sessions else None

    @property
    def maneuver_numbers(self) -> list[int]:
        return sorted(m.number for m in self.entries(ManeuverEntry))

    def maneuver(self, number: int) -> ManeuverEntry:
        """Maneuver ``number``; a KeyError naming the maneuvers there are otherwise."""
        for entry in self.entries(ManeuverEntry):
            if entry.number == number:
                return entry
        raise KeyError(f"the recording has no maneuver {number}; it has {self.maneuver_numbers}")

    def cut_short(self, maneuver: ManeuverEntry, *, stream: str = "paired") -> str | None:
        """What the recording lacks of ``maneuver``'s frames in ``stream`` (``paired``: the
        paired frames of the hard copies, ``frames``: the telemetry identification reads),
        in words; None when it holds them up to the maneuver's end."""
        t = (self.paired if stream == "paired" else self.frames).get("t")
        file = "paired.arrows" if stream == "paired" else "frames.arrows"
        what = f"maneuver {maneuver.number} ({maneuver.t_start:.2f} to {maneuver.t_end:.2f} s)"
        if t is None or t.size == 0:
            return f"{self.folder}: {what} is missing: {file} holds no whole batch of frames"
        if t[-1] < maneuver.t_end - 1e-9:
            return (
                f"{self.folder}: {what} is cut short: {file} ends at {t[-1]:.2f} s "
                "(the recording lost its last batches)"
            )
        return None

    def whole_maneuver(self, number: int, *, stream: str = "paired") -> ManeuverEntry:
        """Maneuver ``number`` (a KeyError as ``maneuver`` when there is none), refused with a
        ``RecordingError`` saying what is missing when ``stream`` lost some of its frames."""
        entry = self.maneuver(number)
        if (missing := self.cut_short(entry, stream=stream)) is not None:
            raise RecordingError(missing)
        return entry

    def events_in(self, maneuver: ManeuverEntry) -> list[EventEntry]:
        return [e for e in self.entries(EventEntry) if e.overlaps(maneuver.t_start, maneuver.t_end)]

    def markers_in(self, maneuver: ManeuverEntry) -> list[MarkerEntry]:
        """The engineers' markers in the maneuver or its pre-roll, in time order."""
        markers = self.entries(MarkerEntry)
        inside = [m for m in markers if m.within(maneuver.t_start, maneuver.t_end)]
        return sorted(inside, key=lambda m: m.t)

    def trim_before(self, maneuver: ManeuverEntry) -> Mapping[str, float] | None:
        """The trim of the last initialize at or before the maneuver's start."""
        inits = [i for i in self.entries(InitializeEntry) if i.t <= maneuver.t_start]
        return inits[-1].trim if inits else None


def read_recording(folder: str | Path) -> Recording:
    """Read a recording, complete or cut short (up to its last flush)."""
    folder = Path(folder)
    if not (folder / "log.jsonl").exists():
        raise FileNotFoundError(f"{folder} is not an overplot recording (no log.jsonl)")
    tables = [
        t for p in sorted(folder.glob("frames*.arrows")) if (t := _read_stream(p)) is not None
    ]
    paired = folder / "paired.arrows"
    return Recording(
        folder,
        frames=_columns(tables[0] if tables else None),
        paired=_columns(_read_stream(paired) if paired.exists() else None),
        log=tuple(read_log(folder / "log.jsonl")),
    )
