"""Maneuvers of a flight file (CSV, Parquet, MATLAB, Chapter 10) as identification records.

A file carries no maneuver marks: its maneuvers are where the pilot's controls of the axis
leave trim (``AxisForm.controls``: the way ``inspect`` lists them and the engine finds them
live), or its surfaces when it has no controls; a gap splits the file and no maneuver spans
one (``windows``). Each maneuver is a record of the axis's surfaces and responses as
perturbations from the mean of its first half second. ``from_recording`` is the same for an
overplot recording, whose maneuvers and trims come with it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from overplot.analysis.airframe import FLOWN_CHANNELS, AxisForm
from overplot.analysis.records import Record, record_from_table
from overplot.analysis.windows import maneuver_windows, time_gaps
from overplot.lti.statespace import FloatArray
from overplot.telemetry.tables import FrameTable


@dataclass(frozen=True)
class FileManeuvers:
    """A file's maneuvers for one axis: their windows (start, end, s), in order, and the
    file's gaps (last time before, first time after, s)."""

    table: FrameTable
    form: AxisForm
    windows: list[tuple[float, float]]
    gaps: list[tuple[float, float]]

    def records(self, numbers: list[int], name: str = "") -> list[Record]:
        """Maneuvers ``numbers`` (1-based) as records, named after the file and the window."""
        return [
            record_from_table(self.table, inputs=self.form.inputs, outputs=self.form.outputs,
                              start_s=self.windows[n - 1][0], end_s=self.windows[n - 1][1],
                              name=name)
            for n in numbers
        ]  # fmt: skip

    def flown_samples(self, numbers: list[int]) -> dict[str, FloatArray]:
        """The measured speed and altitude (``airframe.FLOWN_CHANNELS``, absolute) over the
        maneuvers ``numbers``, for ``airframe.flown_condition``; a channel the file lacks is
        left out."""
        t = self.table.t_s
        kept = [(t >= self.windows[n - 1][0]) & (t < self.windows[n - 1][1]) for n in numbers]
        return {
            c: np.concatenate([self.table.channel(c)[keep] for keep in kept])
            for c in FLOWN_CHANNELS
            if c in self.table.schema and kept
        }


def file_maneuvers(table: FrameTable, form: AxisForm) -> FileManeuvers:
    """The maneuvers of the axis ``form`` in a file read by ``telemetry.sources.read_table``."""
    controls = [c for c in form.controls if c in table.schema] or list(form.inputs)
    movers = {c: table.channel(c) for c in controls if c in table.schema}
    windows = maneuver_windows(table.t_s, movers) if movers else []
    return FileManeuvers(table, form, windows, time_gaps(table.t_s))
