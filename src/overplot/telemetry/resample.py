"""A file's clock: its nominal period, its gaps and its jitter; and the one resampling of a
jittery file onto a uniform grid.

A ground station's clock is not a crystal: a file's time steps scatter around its sample
period (the median step, which gaps do not move). Jitter is data, not an error:

- a step longer than ``GAP_PERIODS`` periods is a gap (a recorder paused between maneuvers):
  it splits the file into segments, and nothing is ever interpolated across one;
- within ``JITTER_LIMIT`` of the period, each segment is resampled onto a uniform grid at the
  period from its first sample, each channel linearly interpolated between the two samples
  around a grid time (a NaN sample stays missing: a grid time next to one is NaN), and the
  reader's ``InputReport`` says so;
- beyond it, the file is left as recorded with a note: a clock that irregular is not jitter
  of one clock (samples merged from several, dropped frames), and what needs a uniform time
  base (identification's records) refuses it in its own one line.

Where it applies: every table read for analysis (``sources.read_table``: identification
needs a uniform time base, to ``records.SAMPLING_TOLERANCE``). Not the frames the engine
takes (``sources.open_frames``): the engine never steps a model once per frame; it steps at
its own ticks (``t_init + k dt``, the card's dt) and interpolates every channel at each tick
between the two frames around it (``compare/session.py``), the same linear interpolation as
here, so a jittery file already gets the right time base there; resampling first would
interpolate twice (a larger error) and record frames the file never held. The engine's
input report carries the jitter as a note all the same.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from overplot.telemetry.tables import FrameTable

GAP_PERIODS = 3.0
"""A time step longer than this many nominal sample periods (the median step) is a gap."""

JITTER_LIMIT = 0.05
"""Jitter up to this fraction of the period is resampled. A few percent is what a ground
station's clock and its time-tagging scatter; a step off by more (a tenth of the period) is a
dropped or merged frame, not jitter, and interpolating it away would hide it."""

UNIFORM = 1e-6
"""Steps within this fraction of the period are uniform already (a uniform clock's float
rounding is ~1e-15, a real clock's jitter ~1e-2): such a file is left with its exact bits."""


def nominal_period_s(t: NDArray[np.float64]) -> float:
    """A recording's sample period, s: its median time step (gaps do not move it)."""
    return float(np.median(np.diff(t))) if t.size > 1 else 0.0


def segment_starts(t: NDArray[np.float64]) -> NDArray[np.int64]:
    """The index of each segment's first sample: 0, then the first sample after each gap (or
    each step back: the start of a new stream, as of a file of two recordings)."""
    steps = np.diff(t)
    after = np.nonzero((steps > GAP_PERIODS * nominal_period_s(t)) | (steps <= 0))[0] + 1
    return np.concatenate(([0], after)).astype(np.int64)


def segments(t: NDArray[np.float64]) -> list[slice]:
    """Each segment of ``t`` (split at its gaps and new streams), as a slice of it."""
    starts = segment_starts(t).tolist()
    return [slice(a, b) for a, b in zip(starts, [*starts[1:], t.size], strict=True)]


@dataclass(frozen=True)
class Clock:
    """A time column's period (s) and its jitter: the largest departure of a step within a
    segment from the period, as a fraction of it, and the time that step ends at
    (``worst_at_s``, None without one)."""

    period_s: float
    jitter: float
    worst_at_s: float | None = None

    @classmethod
    def of(cls, t_s: NDArray[np.float64]) -> Clock:
        t = np.asarray(t_s, dtype=np.float64).reshape(-1)
        period = nominal_period_s(t)
        if t.size < 3 or not period > 0:
            return cls(period, 0.0)
        steps = np.diff(t)
        within = (steps > 0) & (steps <= GAP_PERIODS * period)  # a gap is not jitter
        if not within.any():
            return cls(period, 0.0)
        departure = np.where(within, np.abs(steps - period), 0.0)
        worst = int(np.argmax(departure))
        return cls(period, float(departure[worst]) / period, float(t[worst + 1]))

    @property
    def uniform(self) -> bool:
        return self.jitter <= UNIFORM

    @property
    def resamplable(self) -> bool:
        return not self.uniform and self.jitter <= JITTER_LIMIT

    def describe(self) -> str:
        """``clock jitter up to 3.2 % of the 40 ms period``."""
        return f"clock jitter up to {_percent(self.jitter, 1)} of the {_ms(self.period_s)} period"


def _ms(period_s: float) -> str:
    return f"{period_s * 1e3:.4g} ms"


def _percent(fraction: float, decimals: int) -> str:
    return f"{100 * fraction:.{decimals}f} %"


def uniform_grid(t: NDArray[np.float64], period_s: float) -> NDArray[np.float64]:
    """One segment's times on a grid of ``period_s`` from its first sample to its last (a grid
    time beyond the last sample by less than ``UNIFORM`` of a period is kept: float rounding)."""
    n = int(np.floor((t[-1] - t[0]) / period_s + UNIFORM)) + 1
    return np.asarray(t[0] + period_s * np.arange(n), dtype=np.float64)


def interpolate(
    t: NDArray[np.float64], values: NDArray[np.float64], grid: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``values`` (n, channels) at ``t`` (one segment, increasing), linearly interpolated at
    the ``grid`` times within it: from the two samples around each grid time, so a NaN in
    either gives NaN (never bridged over, as ``np.interp`` of the finite samples would)."""
    if t.size < 2:
        return values.copy()
    i = np.clip(np.searchsorted(t, grid, side="right") - 1, 0, t.size - 2)
    w = np.clip((grid - t[i]) / (t[i + 1] - t[i]), 0.0, 1.0)[:, None]
    left, right = values[i], values[i + 1]
    out = left + w * (right - left)
    exact = w[:, 0] == 0.0  # a grid time on a sample takes it, even beside a NaN
    out[exact] = left[exact]
    return np.asarray(out, dtype=np.float64)


def resample(table: FrameTable) -> FrameTable:
    """The table on a uniform grid at its period when its clock jitters within
    ``JITTER_LIMIT`` (with a note in its input report), else the table as read (a note when
    the jitter is beyond the limit). Gaps stay gaps."""
    clock = Clock.of(table.t_s)
    if clock.uniform:
        return table
    if not clock.resamplable:
        note = (
            f"{clock.describe()}, over the {_percent(JITTER_LIMIT, 0)} that is resampled: left "
            "as recorded (not a uniform time base)"
        )
        return replace(table, input=replace(table.input, notes=[*table.input.notes, note]))
    grids, values = [], []
    for part in segments(table.t_s):
        grids.append(uniform_grid(table.t_s[part], clock.period_s))
        values.append(interpolate(table.t_s[part], table.values[part], grids[-1]))
    note = f"{clock.describe()}: resampled onto a uniform {_ms(clock.period_s)} grid"
    return FrameTable(
        table.schema,
        np.concatenate(grids),
        np.concatenate(values),
        replace(table.input, notes=[*table.input.notes, note]),
    )


def jitter_note(t_s: NDArray[np.float64]) -> str | None:
    """What the engine's input report says of a file's clock: its jitter, if it has any."""
    clock = Clock.of(t_s)
    if clock.uniform:
        return None
    return f"{clock.describe()}: each model tick is interpolated between the frames around it"
