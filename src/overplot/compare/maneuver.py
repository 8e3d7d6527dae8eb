"""The maneuver lifecycle: armed after initialize, started by the first input beyond a
threshold, ended after a quiet period, by the operator, by a new initialize, by the data
stopping, or when it has lasted ``max_s`` (a held input would keep it open for ever); numbered.

Every ending goes through ``_halt``, so that a maneuver is never dropped without an end time
and a reason (``halted_by``, one of ``ENDINGS``): the session keeps it, the engine scores,
records and prints it whatever ended it.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, overload

import numpy as np
from numpy.typing import NDArray

from overplot.channels import MANEUVER_QUIET_S
from overplot.lti.statespace import FloatArray

BoolArray = NDArray[np.bool_]

# What counts as an input: beyond the stick deadband with margin, or a surface moved.
DEFAULT_THRESHOLDS = {
    "stick_pitch_in": 0.1,
    "stick_roll_in": 0.1,
    "pedal_in": 0.1,
    "elevator_deg": 0.5,
    "aileron_deg": 0.5,
    "rudder_deg": 0.5,
}
MAX_MANEUVER_S = 120.0
"""A maneuver's maximum length by default, s: longer than any of the paper's (a sweep is
about 30 s), short enough that a held input does not keep frames for an hour."""

# What ended a maneuver (``Maneuver.halted_by``), and how the summaries say it.
QUIET = "quiet"
OPERATOR = "operator"
INITIALIZE = "initialize"
TOO_LONG = "too long"
LOST = "lost"
END_OF_DATA = "end of data"
NEW_STREAM = "new stream"
ENDINGS = {
    QUIET: "ended: the inputs went quiet",
    OPERATOR: "halted by the operator",
    INITIALIZE: "cut short: halted by an initialize",
    TOO_LONG: "cut short: too long, closed at the maximum length",
    LOST: "cut short: lost, the data stopped",
    END_OF_DATA: "cut short: the data ended",
    NEW_STREAM: "cut short: a new stream began (the source restarted)",
}
CUT_SHORT = frozenset({INITIALIZE, TOO_LONG, LOST, END_OF_DATA, NEW_STREAM})
"""The endings that leave a maneuver unfinished: its scores cover only what was flown."""


@overload
def too_long(elapsed_s: float, max_s: float) -> bool: ...
@overload
def too_long(elapsed_s: FloatArray, max_s: float) -> BoolArray: ...
def too_long(elapsed_s: float | FloatArray, max_s: float) -> bool | BoolArray:
    """Whether a maneuver ``elapsed_s`` after its start has lasted its maximum length (a
    number, or an array of them: the live tracker and the batch path judge alike)."""
    return elapsed_s >= max_s - 1e-9


@overload
def gone_quiet(since_input_s: float, quiet_s: float) -> bool: ...
@overload
def gone_quiet(since_input_s: FloatArray, quiet_s: float) -> BoolArray: ...
def gone_quiet(since_input_s: float | FloatArray, quiet_s: float) -> bool | BoolArray:
    """Whether the inputs have been quiet long enough, ``since_input_s`` after the last."""
    return since_input_s >= quiet_s


def any_moving(inputs: Mapping[str, Any], thresholds: Mapping[str, float]) -> Any:
    """Whether any input (minus trim; a number, or an array over a flight's ticks) is
    beyond its threshold: what starts a maneuver and keeps it going."""
    moving: Any = False
    for name, value in inputs.items():
        moving = moving | (abs(value) > thresholds.get(name, float("inf")))
    return moving


def describe_ending(halted_by: str) -> str:
    """How a summary says what ended a maneuver (``halted_by`` itself when unknown)."""
    return ENDINGS.get(halted_by, halted_by or "open")


class ManeuverState(enum.Enum):
    IDLE = "idle"  # not initialized: nothing to compare against
    ARMED = "armed"  # initialized, waiting for the pilot's first input
    ACTIVE = "active"  # an input came; frames belong to the maneuver
    LOST = "lost"  # the data stopped too long: initialize again


@dataclass
class Maneuver:
    number: int
    t_start: float
    t_end: float | None = None
    halted_by: str = ""  # one of ENDINGS once it has ended

    @property
    def cut_short(self) -> bool:
        return self.halted_by in CUT_SHORT


@dataclass
class ManeuverTracker:
    """Decides, frame by frame, which maneuver a frame belongs to.

    A maneuver closed as ``too long`` is not followed by another while the input that held
    it stays: the next one starts with an input after the controls have come back inside
    their thresholds (else a held pedal would make a maneuver every ``max_s``).
    """

    quiet_s: float = MANEUVER_QUIET_S
    thresholds: Mapping[str, float] = field(default_factory=lambda: dict(DEFAULT_THRESHOLDS))
    max_s: float = MAX_MANEUVER_S
    state: ManeuverState = ManeuverState.IDLE
    current: Maneuver | None = None
    count: int = 0
    _last_input_t: float = 0.0
    _held: bool = False  # closed as too long, the input still held

    def __post_init__(self) -> None:
        if not (math.isfinite(self.max_s) and self.max_s > 0):
            raise ValueError(
                f"a maneuver's maximum length must be a positive number of seconds, "
                f"got {self.max_s}"
            )

    def arm(self, t_s: float) -> Maneuver | None:
        """Initialize: wait for the next input. A maneuver in progress ends here, halted by
        the initialize, and is returned (None when none was active)."""
        finished = self._halt(t_s, INITIALIZE)
        self.state = ManeuverState.ARMED
        self._held = False
        return finished

    def new_stream(self, t_s: float) -> Maneuver | None:
        """The source started again: a maneuver in progress ends (``new stream``, at the old
        stream's last time ``t_s``) and nothing is armed until the next initialize."""
        finished = self._halt(t_s, NEW_STREAM)
        self.state = ManeuverState.IDLE
        self._held = False
        return finished

    def lose(self, t_s: float) -> Maneuver | None:
        finished = self._halt(t_s, LOST)
        self.state = ManeuverState.LOST
        return finished

    def _halt(self, t_s: float, why: str) -> Maneuver | None:
        finished = self.current
        if finished is not None:
            finished.t_end = t_s
            finished.halted_by = why
        self.current = None
        if self.state is ManeuverState.ACTIVE:
            self.state = ManeuverState.ARMED
        return finished

    def halt(self, t_s: float, why: str = OPERATOR) -> Maneuver | None:
        """End the maneuver now; returns it (None when none was active)."""
        return self._halt(t_s, why)

    def update(
        self, t_s: float, inputs: Mapping[str, float]
    ) -> tuple[Maneuver | None, Maneuver | None]:
        """Inputs minus trim at ``t_s``; returns (started, finished) maneuvers, if any."""
        moving = bool(any_moving(inputs, self.thresholds))
        if moving:
            self._last_input_t = t_s
        else:
            self._held = False
        if self.state is ManeuverState.ARMED and moving and not self._held:
            self.count += 1
            self.current = Maneuver(self.count, t_s)
            self.state = ManeuverState.ACTIVE
            return self.current, None
        if self.state is ManeuverState.ACTIVE and self.current is not None:
            if too_long(t_s - self.current.t_start, self.max_s):
                self._held = moving
                return None, self._halt(t_s, TOO_LONG)
            if gone_quiet(t_s - self._last_input_t, self.quiet_s):
                return None, self._halt(t_s, QUIET)
        return None, None
