"""Despiking a record before an identification: its output spikes excluded, its input spikes
mended. The rule that finds a spike is ``telemetry.spikes`` (shared with the comparison's
verdicts)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from overplot.analysis.records import Record
from overplot.telemetry.spikes import find_spikes as find_spikes
from overplot.telemetry.spikes import leave_one_out_residual


@dataclass(frozen=True)
class Despiked:
    """A record with its spikes excluded (outputs NaN) or mended (inputs replaced by the
    prediction from their neighbours), and where they were: channel -> sample times, s."""

    record: Record
    spikes: dict[str, list[float]]

    @property
    def count(self) -> int:
        return sum(len(times) for times in self.spikes.values())


def despike(record: Record, *, inputs: bool = True, **options: float) -> Despiked:
    """Exclude the output spikes of a record (NaN) and mend its input spikes.

    Inputs drive the model's simulation, so a spiked input sample cannot be left out; it is
    replaced by the cubic through its neighbours. ``options`` go to ``find_spikes``.
    """
    z = np.array(record.z)
    u = np.array(record.u)
    found: dict[str, list[float]] = {}
    for j, name in enumerate(record.outputs):
        mask = find_spikes(z[:, j], **options)
        if np.any(mask):
            z[mask, j] = np.nan
            found[name] = [float(t) for t in record.t_s[mask]]
    if inputs:
        for j, name in enumerate(record.inputs):
            mask = find_spikes(u[:, j], **options)
            if np.any(mask):
                u[mask, j] -= leave_one_out_residual(u[:, j])[mask]
                found[name] = [float(t) for t in record.t_s[mask]]
    mended = Record(record.t_s, record.inputs, record.outputs, u, z, record.name)
    return Despiked(mended, found)
