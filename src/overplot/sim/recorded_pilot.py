"""A recorded pilot: the pilot's controls of a flight file flown again through the simulator.

The file's ``PILOT_CONTROLS`` (after its channel map: ``stick_pitch_in``, ``stick_roll_in``,
``pedal_in``) are read as every file is (``telemetry.sources.read_table``: a jittery clock on
a uniform grid), and each control is linearly interpolated between the file's samples at the
simulator's frame times (its own rate, the flight-control system's frame), the file's first
sample at the simulator's time 0. A control the file lacks is held at zero (centred, as at
trim); a missing sample (NaN) is bridged by its finite neighbours, since a stick is never
"unknown" to the aircraft. The flight lasts the file's duration (its span plus one period).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from overplot.channels import PILOT_CONTROLS
from overplot.errors import DecodeError
from overplot.sim.pilot import Script
from overplot.telemetry.channel_map import ChannelMap
from overplot.telemetry.resample import nominal_period_s
from overplot.telemetry.sources import read_table


class RecordedPilot:
    """Flies a file's recorded controls (see the module docstring); ``script`` is the
    Script-like plan of the flight (its name, its duration, no scripted inputs)."""

    def __init__(self, path: str | os.PathLike[str], channel_map: ChannelMap | None = None) -> None:
        table = read_table(path, channel_map)
        t = table.t_s
        if t.size < 2:
            raise DecodeError(f"{path}: {t.size} frame; the pilot's inputs need two at least")
        self._t_s = t - t[0]
        self._controls: dict[str, NDArray[np.float64]] = {}
        for control in PILOT_CONTROLS:
            if control in table.schema:
                values = table.channel(control)
                finite = np.isfinite(values)
                if not finite.any():
                    raise DecodeError(f"{path}: {control} has no finite sample")
                self._controls[control] = np.interp(self._t_s, self._t_s[finite], values[finite])
        self.held = tuple(c for c in PILOT_CONTROLS if c not in self._controls)
        """The controls the file lacks, held at zero."""
        self.notes = list(table.input.notes)
        self.script = Script(
            f"inputs:{Path(path).name}",
            f"the pilot's controls recorded in {Path(path).name}",
            float(self._t_s[-1] + nominal_period_s(t)),
            (),
        )

    @property
    def duration_s(self) -> float:
        return self.script.duration_s

    def controls(self, t_s: float) -> dict[str, float]:
        """The pilot's controls at simulator time ``t_s``, interpolated from the file."""
        return {
            c: float(np.interp(t_s, self._t_s, self._controls[c])) if c in self._controls else 0.0
            for c in PILOT_CONTROLS
        }
