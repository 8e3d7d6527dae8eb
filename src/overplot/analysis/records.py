"""A maneuver record: the perturbation time histories identification and fits work on.

A record holds, on one uniform time base, the inputs that drove the aircraft (measured surface
positions, or the pilot's controls) and the responses, both as perturbations from the trim
the maneuver started at (the seed paper's second way of initializing: subtract the trim from
every measurement). A response sample that must not count (a detected spike, a dropout) is
NaN; inputs are never NaN, since they drive the model's simulation.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from overplot.channels import validate_name
from overplot.errors import ModelError
from overplot.lti.statespace import FloatArray
from overplot.telemetry.tables import FrameTable

TRIM_WINDOW_S = 0.5
"""Default length of the quiet stretch at a record's start whose mean is taken as its trim."""

SAMPLING_TOLERANCE = 1e-3
"""Largest accepted deviation of a sample interval from the record's, as a fraction of it."""


@dataclass(frozen=True, eq=False)
class Record:
    """One maneuver's perturbation time histories.

    Parameters
    ----------
    t_s
        Sample times, s, uniformly spaced (shape (frames,)).
    inputs, outputs
        Channel names (with units: ``aileron_deg``, ``p_dps``).
    u
        Input perturbations, shape (frames, inputs), finite.
    z
        Measured output perturbations, shape (frames, outputs); NaN marks an excluded sample.
    name
        What the record is (for tables and messages): ``"x29-fig7 2.0-12.0 s"``.
    """

    t_s: FloatArray
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    u: FloatArray
    z: FloatArray
    name: str = ""

    def __post_init__(self) -> None:
        t = np.array(self.t_s, dtype=np.float64).reshape(-1)
        u = np.array(self.u, dtype=np.float64)
        z = np.array(self.z, dtype=np.float64)
        frames = t.size
        if u.shape != (frames, len(self.inputs)):
            raise ModelError(f"u has shape {u.shape} but should be ({frames}, {len(self.inputs)})")
        if z.shape != (frames, len(self.outputs)):
            raise ModelError(f"z has shape {z.shape} but should be ({frames}, {len(self.outputs)})")
        if frames < 3:
            raise ModelError(f"record {self.name!r} has {frames} samples; at least 3 are needed")
        if not np.all(np.isfinite(u)):
            raise ModelError(f"record {self.name!r}: inputs must be finite (NaN found)")
        steps = np.diff(t)
        dt = float(np.median(steps))
        if not dt > 0 or np.max(np.abs(steps - dt)) > SAMPLING_TOLERANCE * dt:
            raise ModelError(
                f"record {self.name!r}: samples must be uniformly spaced; intervals range "
                f"from {steps.min():.6g} to {steps.max():.6g} s"
            )
        for name in (*self.inputs, *self.outputs):
            validate_name(name)
        for array in (t, u, z):
            array.setflags(write=False)
        object.__setattr__(self, "t_s", t)
        object.__setattr__(self, "u", u)
        object.__setattr__(self, "z", z)
        object.__setattr__(self, "inputs", tuple(self.inputs))
        object.__setattr__(self, "outputs", tuple(self.outputs))

    @property
    def dt_s(self) -> float:
        """The sample interval, s."""
        return float(np.median(np.diff(self.t_s)))

    @property
    def frames(self) -> int:
        return int(self.t_s.size)

    def input(self, name: str) -> FloatArray:
        return self.u[:, _index(self.inputs, name, "input")]

    def output(self, name: str) -> FloatArray:
        return self.z[:, _index(self.outputs, name, "output")]

    def select(
        self, *, inputs: Sequence[str] | None = None, outputs: Sequence[str] | None = None
    ) -> Record:
        """The same record with a subset (or a reordering) of its inputs and outputs."""
        ins = self.inputs if inputs is None else tuple(inputs)
        outs = self.outputs if outputs is None else tuple(outputs)
        cols_u = [_index(self.inputs, n, "input") for n in ins]
        cols_z = [_index(self.outputs, n, "output") for n in outs]
        return Record(self.t_s, ins, outs, self.u[:, cols_u], self.z[:, cols_z], self.name)

    def window(self, start_s: float, end_s: float) -> Record:
        """The samples with ``start_s <= t < end_s`` (perturbations unchanged)."""
        keep = (self.t_s >= start_s) & (self.t_s < end_s)
        name = f"{self.name} {start_s:g}-{end_s:g} s".strip()
        return Record(self.t_s[keep], self.inputs, self.outputs, self.u[keep], self.z[keep], name)

    def with_outputs(self, z: ArrayLike) -> Record:
        """The same record with other output samples (same shape), e.g. after despiking."""
        return Record(self.t_s, self.inputs, self.outputs, self.u, np.asarray(z), self.name)


def record_from_channels(
    t_s: ArrayLike,
    channels: Mapping[str, ArrayLike],
    *,
    inputs: Sequence[str],
    outputs: Sequence[str],
    trim: Mapping[str, float] | None = None,
    trim_window_s: float = TRIM_WINDOW_S,
    name: str = "",
) -> Record:
    """A record from absolute channel time histories, as perturbations from a trim.

    Parameters
    ----------
    t_s
        Sample times, s.
    channels
        Absolute values per channel name (``{"p_dps": array, ...}``), in the channels' units.
    inputs, outputs
        Which channels drive the model and which it predicts.
    trim
        The trim value of each channel; missing channels (or ``None``) take the mean of the
        first ``trim_window_s`` seconds, where the pilot holds the trim before a maneuver.
    name
        For tables and messages.
    """
    t = np.asarray(t_s, dtype=np.float64).reshape(-1)
    quiet = t < t[0] + trim_window_s
    if not np.any(quiet):
        raise ModelError(f"no samples in the first {trim_window_s} s to take the trim from")

    def perturbation(channel: str) -> FloatArray:
        if channel not in channels:
            raise KeyError(f"no channel {channel!r}; the channels are {sorted(channels)}")
        values = np.asarray(channels[channel], dtype=np.float64).reshape(-1)
        if values.size != t.size:
            raise ModelError(f"channel {channel!r} has {values.size} samples, time {t.size}")
        if trim is not None and channel in trim:
            reference = float(trim[channel])
        else:
            reference = float(np.nanmean(values[quiet]))
        return values - reference

    u = np.column_stack([perturbation(c) for c in inputs])
    z = np.column_stack([perturbation(c) for c in outputs])
    return Record(t, tuple(inputs), tuple(outputs), u, z, name)


def record_from_table(
    table: FrameTable,
    *,
    inputs: Sequence[str],
    outputs: Sequence[str],
    start_s: float | None = None,
    end_s: float | None = None,
    trim: Mapping[str, float] | None = None,
    name: str = "",
) -> Record:
    """The maneuver between ``start_s`` and ``end_s`` of flight data read by the telemetry
    readers (``telemetry.sources.read_table``), as a record: perturbations from the trim
    (given, or the mean of the window's first half second). ``name`` names the source; the
    record's name adds the window.

    Raises
    ------
    ModelError
        For a window without samples, a channel the table lacks, or time that does not
        increase uniformly (to ``SAMPLING_TOLERANCE``: resample a jittery recording first).
    """
    t = table.t_s
    keep = (t >= (t[0] if start_s is None else start_s)) & (
        t < (np.inf if end_s is None else end_s)
    )
    if not np.any(keep):
        raise ModelError(f"{name}: no samples between {start_s} and {end_s} s")
    missing = [c for c in (*inputs, *outputs) if c not in table.schema]
    if missing:
        raise ModelError(
            f"{name}: no channel {missing[0]!r} (the data has {', '.join(table.schema.names)})"
        )
    window = {c: table.channel(c)[keep] for c in (*inputs, *outputs)}
    label = f"{name} {t[keep][0]:g}-{t[keep][-1]:g} s".strip()
    return record_from_channels(
        t[keep], window, inputs=inputs, outputs=outputs, trim=trim, name=label
    )


def _index(names: tuple[str, ...], name: str, kind: str) -> int:
    try:
        return names.index(name)
    except ValueError:
        raise KeyError(f"no {kind} named {name!r}; the {kind}s are {list(names)}") from None
