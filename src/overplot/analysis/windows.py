"""Maneuver windows in a recording that carries no maneuver marks (a CSV or ``.mat`` file).

A maneuver is where the pilot's inputs (or the surfaces) leave their trim: each stretch in
which some input departs from its trim by more than ``ACTIVE_FRACTION`` of its largest
departure, stretches closer than ``MERGE_S`` joined (a doublet is one maneuver, not two
pulses), then widened by ``LEAD_S`` before (the quiet trim the record's perturbations are
taken from) and ``DECAY_S`` after (the free response). Windows never overlap.

Gaps are data, not errors: a time step longer than ``GAP_PERIODS`` nominal sample periods (a
recorder paused between maneuvers) splits the recording into segments, and no window spans a
gap (``time_gaps`` lists them, for the user to be told).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike, NDArray

from overplot.analysis.records import TRIM_WINDOW_S
from overplot.channels import MANEUVER_QUIET_S
from overplot.errors import ModelError
from overplot.telemetry.resample import GAP_PERIODS as GAP_PERIODS  # re-exported: gaps, here
from overplot.telemetry.resample import nominal_period_s
from overplot.telemetry.resample import segment_starts as _segment_starts

ACTIVE_FRACTION = 0.1
MERGE_S = MANEUVER_QUIET_S
LEAD_S = 1.0
DECAY_S = 4.0


def time_gaps(t_s: ArrayLike) -> list[tuple[float, float]]:
    """Each gap of a recording's time, (last time before, first time after), s, in order."""
    t = np.asarray(t_s, dtype=np.float64).reshape(-1)
    return [(float(t[i - 1]), float(t[i])) for i in _segment_starts(t)[1:]]


NOISE_SIGMAS = 5.0
"""An input is active only where it departs from trim by more than this many of its noise
sigmas: below, the departure is the instrument's noise (five sigma: about one false sample in
two million), and a trace that never departs further was not flown at all."""


def noise_sigma(trace: NDArray[np.float64]) -> float:
    """A trace's white-noise sigma from its first differences (the median absolute one,
    scaled to a Gaussian's sigma and divided by sqrt 2): a maneuver's few large steps do not
    move a median, and a slow motion's small ones hardly do."""
    steps = np.diff(trace[np.isfinite(trace)])
    if steps.size == 0:
        return 0.0
    return float(1.4826 * np.median(np.abs(steps - np.median(steps))) / np.sqrt(2.0))


def maneuver_windows(
    t_s: ArrayLike, inputs: Mapping[str, ArrayLike], *, trim_s: float = TRIM_WINDOW_S
) -> list[tuple[float, float]]:
    """The (start, end) times, s, of the maneuvers in a recording, in order.

    ``inputs`` are absolute traces (stick, pedal or surfaces); each one's trim is its mean
    over the first ``trim_s`` seconds of the recording.
    """
    t = np.asarray(t_s, dtype=np.float64).reshape(-1)
    if not inputs:
        raise ModelError("no input traces to find maneuvers in")
    active = np.zeros(t.size, dtype=bool)
    quiet = t < t[0] + trim_s
    for name, values in inputs.items():
        trace = np.asarray(values, dtype=np.float64).reshape(-1)
        if trace.size != t.size:
            raise ModelError(f"input {name!r} has {trace.size} samples, time {t.size}")
        departure = np.abs(trace - float(np.nanmean(trace[quiet])))
        largest = float(np.nanmax(departure))
        floor = NOISE_SIGMAS * noise_sigma(trace)
        if largest > floor:  # an input that never left its noise (a stick not flown) is quiet
            active |= departure > max(ACTIVE_FRACTION * largest, floor)
    period = nominal_period_s(t)
    # Segment bounds: a window starts no earlier than its segment's first sample and ends no
    # later than one period after its last, so none spans a gap.
    starts = _segment_starts(t)
    segment = np.searchsorted(starts, np.arange(t.size), side="right") - 1
    stretches: list[list[float]] = []  # [first, last, segment]
    for k in np.nonzero(active)[0]:
        if stretches and segment[k] == stretches[-1][2] and t[k] - stretches[-1][1] <= MERGE_S:
            stretches[-1][1] = float(t[k])
        else:
            stretches.append([float(t[k]), float(t[k]), int(segment[k])])
    ends = np.concatenate((starts[1:] - 1, [t.size - 1]))
    windows: list[tuple[float, float]] = []
    for i, (first, last, seg) in enumerate(stretches):
        s = int(seg)
        start = max(float(t[starts[s]]), first - LEAD_S, windows[-1][1] if windows else -np.inf)
        following = stretches[i + 1][0] - LEAD_S if i + 1 < len(stretches) else np.inf
        end = min(float(t[ends[s]]) + period, last + DECAY_S, following)
        windows.append((start, float(end)))
    return windows
