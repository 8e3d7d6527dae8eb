"""Frequency and damping per axis, for the flight, linear and nonlinear traces side by side.

Picks the input and the channel that show an axis's mode, so that an engineer asks for "the
Dutch roll of maneuver 3" rather than for a transfer function:

- ``pitch``: the pitch rate ``q_dps`` against the pilot's stick (the augmented, closed-loop
  short period, the only one that is meaningful on an aircraft like the X-29A whose bare
  airframe is unstable; methods.md), or against the elevator where no stick is recorded;
- ``dutch_roll``: the sideslip ``beta_deg`` (else ``r_dps``, else ``p_dps``) against the
  rudder (else the pedal, else the aileron: a lateral stick input excites it too);
- ``roll``: the roll rate ``p_dps`` against the aileron (else the lateral stick), and the
  rudder beside it (the pedal beside the stick; ``ALSO_INPUTS``) where it moved: the
  flight-control system's interconnect moves the rudder with the aileron, and a lateral
  maneuver may hold a pedal input too, whose roll rate a fit on the aileron alone would
  ascribe to it (DEMO-TP2's linear model: 3.09 rad/s on the aileron alone, 6.8 with the
  measured rudder moving too, the roll pole 3.08). The fit's real pole is the roll
  subsidence (``ModeEstimate.pole_radps``, time constant its inverse), its oscillatory pair
  the Dutch roll as the roll rate sees it.

Traces are taken as given, absolute or not: each is referred to its own mean over the first
half second of the window (its trim). Spikes in any trace are excluded (``outliers``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from overplot.analysis.modes import ModeEstimate, frequency_and_damping
from overplot.analysis.outliers import find_spikes
from overplot.analysis.records import TRIM_WINDOW_S
from overplot.errors import ModelError
from overplot.lti.statespace import FloatArray

AXIS_SIGNALS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "pitch": (("stick_pitch_in", "elevator_deg"), ("q_dps",)),
    "dutch_roll": (("rudder_deg", "pedal_in", "aileron_deg"), ("beta_deg", "r_dps", "p_dps")),
    "roll": (("aileron_deg", "stick_roll_in"), ("p_dps",)),
}
"""Per axis: the inputs and the channels to use, in order of preference."""
ALSO_INPUTS: dict[str, dict[str, str]] = {
    "roll": {"aileron_deg": "rudder_deg", "stick_roll_in": "pedal_in"},
}
"""Per axis and chosen input: the input fitted beside it, where recorded (and moving)."""
SOURCE_HOLDS = {"linear": "zoh"}
"""How each source's response holds its inputs, for the fit (``modes.HOLDS``): the linear
model is its card's difference equations stepped on each sample as it comes (a zero-order
hold); the flight and the nonlinear model move through the samples (the triangle hold).
DEMO-TP2's linear roll rate, fitted with the triangle hold, gave 2.73 rad/s, its card's
roll pole 3.08 (3.09 with the zero-order hold)."""


@dataclass(frozen=True)
class AxisModes:
    """One axis's mode per source, and which input and channel it was taken from."""

    axis: str
    input: str
    channel: str
    modes: dict[str, ModeEstimate]


def _perturbation(t: FloatArray, values: ArrayLike) -> FloatArray:
    trace = np.array(values, dtype=np.float64).reshape(-1)
    if trace.size != t.size:
        raise ModelError(f"a trace has {trace.size} samples, time {t.size}")
    trace[find_spikes(trace)] = np.nan
    quiet = t < t[0] + TRIM_WINDOW_S
    return trace - float(np.nanmean(trace[quiet]))


def _first(preferred: Sequence[str], available: set[str], what: str) -> str:
    for name in preferred:
        if name in available:
            return name
    raise ModelError(f"no {what} among {sorted(available)}; expected one of {list(preferred)}")


def axis_modes(
    t_s: ArrayLike,
    inputs: Mapping[str, ArrayLike],
    responses: Mapping[str, Mapping[str, ArrayLike]],
    *,
    axis: str,
    input: str | None = None,
    channel: str | None = None,
    method: str = "fit",
    hold: str | Mapping[str, str] | None = None,
) -> AxisModes:
    """Frequency and damping of an axis's mode over one maneuver window, per source.

    Parameters
    ----------
    t_s
        Sample times of the window, s.
    inputs
        The measured inputs over the window by channel (``{"rudder_deg": ...}``): every
        source is driven by them.
    responses
        Source -> channel -> trace, e.g. ``{"flight": {"beta_deg": ...}, "linear": {...}}``.
    axis
        ``"pitch"``, ``"dutch_roll"`` or ``"roll"`` (``AXIS_SIGNALS``).
    input, channel
        Override the choice.
    method, hold
        As ``modes.frequency_and_damping`` (``hold`` by default ``SOURCE_HOLDS``).
    """
    if axis not in AXIS_SIGNALS:
        raise ModelError(f"axis must be one of {sorted(AXIS_SIGNALS)}, got {axis!r}")
    if not responses:
        raise ModelError("no response traces given")
    preferred_inputs, preferred_channels = AXIS_SIGNALS[axis]
    t = np.asarray(t_s, dtype=np.float64).reshape(-1)
    chosen_input = input or _first(preferred_inputs, set(inputs), "input")
    shared = set.intersection(*(set(traces) for traces in responses.values()))
    chosen_channel = channel or _first(preferred_channels, shared, "channel in every source")
    also = ALSO_INPUTS.get(axis, {}).get(chosen_input, "") if input is None else ""
    names = [chosen_input, *([also] if also in inputs else [])]
    columns = []
    for name in names:
        u = _perturbation(t, inputs[name])
        if np.any(np.isnan(u)):  # a spiked input sample: mended from its neighbours
            u = np.interp(t, t[~np.isnan(u)], u[~np.isnan(u)])
        columns.append(u)
    traces = {
        source: _perturbation(t, traces[chosen_channel]) for source, traces in responses.items()
    }
    # A roll-rate trace carries the roll mode besides the Dutch roll.
    real_pole = chosen_channel == "p_dps"
    drive = np.column_stack(columns) if len(columns) > 1 else columns[0]
    held = SOURCE_HOLDS if hold is None else hold
    modes = frequency_and_damping(t, drive, traces, method=method, real_pole=real_pole,
                                  hold=held)  # fmt: skip
    return AxisModes(axis, chosen_input, chosen_channel, modes)
