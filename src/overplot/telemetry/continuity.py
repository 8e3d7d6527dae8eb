"""Whether a frame continues its stream: the one judgment of source time that the engine's
session (live and in replay) and the live display's intake share, and the one reading of a
sequence number that the datagram decoders share.

Source time (``Continuity``): a frame whose time advances is taken. One at the same time is a
``duplicate``, one a little behind (up to ``BACK_TOLERANCE_S``) is ``out_of_order``: both are
refused and counted, since a model must never be stepped twice or backwards. A frame further
behind is the sign of a new stream: a restarted sender, the next recording of a file made of
two, a ground station's resync. One such frame alone could be a datagram delayed on the
network, so it is refused too (``out_of_order``) until ``CONFIRM_FRAMES`` of them in a row,
each later than the one before, confirm it: the last of them starts the new stream
(``NEW_STREAM``) and what was judged against the old stream's time is void.

Sequence numbers (``sequence_step``): a step of one is the next datagram; a larger step up
to ``window`` counts the datagrams between as missing; a step further than ``window``, either
way, is a jump (a restarted or resynchronized sender, or garbage), counted once, never as
millions of lost packets.
"""

from __future__ import annotations

import enum
from collections.abc import Iterable
from dataclasses import dataclass

from overplot.telemetry.frame import Frame

BACK_TOLERANCE_S = 0.5  # far above any network reordering (ms), below a restart's jump (s)
CONFIRM_FRAMES = 3  # 75 ms at 40 frames/s: one late datagram never ends a stream


class Verdict(enum.Enum):
    TAKEN = "taken"
    DUPLICATE = "duplicate"
    OUT_OF_ORDER = "out_of_order"
    NEW_STREAM = "new_stream"

    @property
    def taken(self) -> bool:
        """Whether the frame goes on (the first of a new stream does)."""
        return self is Verdict.TAKEN or self is Verdict.NEW_STREAM


@dataclass(frozen=True, slots=True)
class StreamBreak:
    """Where a new stream began: the old stream's last source time and the new one's first."""

    previous_t_s: float
    t_s: float


class Continuity:
    """Judges each frame's source time against the stream's (see the module docstring).

    Parameters
    ----------
    back_tolerance_s
        How far behind the last time taken a frame is only out of order, s.
    confirm_frames
        How many frames in a row further behind start a new stream.
    """

    def __init__(
        self, *, back_tolerance_s: float = BACK_TOLERANCE_S, confirm_frames: int = CONFIRM_FRAMES
    ) -> None:
        self.back_tolerance_s = back_tolerance_s
        self.confirm_frames = max(1, confirm_frames)
        self.last_t_s: float | None = None
        self.last_break: StreamBreak | None = None
        self.breaks = 0
        self._behind: list[float] = []  # the frames far behind, in a row, each later

    def judge(self, t_s: float) -> Verdict:
        """The verdict on a frame at source time ``t_s`` (taken ones move the stream on)."""
        last = self.last_t_s
        if last is None or t_s > last:
            self.last_t_s, self._behind = t_s, []
            return Verdict.TAKEN
        if t_s == last:
            return Verdict.DUPLICATE
        if last - t_s <= self.back_tolerance_s:
            return Verdict.OUT_OF_ORDER
        if not self._behind or t_s <= self._behind[-1]:
            self._behind = []
        self._behind.append(t_s)
        if len(self._behind) < self.confirm_frames:
            return Verdict.OUT_OF_ORDER
        self.last_break = StreamBreak(last, t_s)
        self.breaks += 1
        self.last_t_s, self._behind = t_s, []
        return Verdict.NEW_STREAM


def current_stream(frames: Iterable[Frame]) -> list[Frame]:
    """The frames of the last stream in ``frames`` (oldest first), those a ``Continuity``
    takes: what a session started now may be primed with."""
    continuity = Continuity()
    kept: list[Frame] = []
    for frame in frames:
        verdict = continuity.judge(frame.t_s)
        if verdict is Verdict.NEW_STREAM:
            kept = []
        if verdict.taken:
            kept.append(frame)
    return kept


class SeqStep(enum.Enum):
    NEXT = "next"
    DUPLICATE = "duplicate"
    LATE = "late"  # behind the last, within the window: reordered on the way
    JUMP = "jump"  # further than the window either way: the numbering started again


def sequence_step(seq: int, last_seq: int, *, modulus: int, window: int) -> tuple[SeqStep, int]:
    """What sequence number ``seq`` after ``last_seq`` says (numbers modulo ``modulus``):
    the kind of step and, for ``NEXT``, how many datagrams between went missing."""
    step = (seq - last_seq) % modulus
    if step >= modulus // 2:
        step -= modulus
    if step == 0:
        return SeqStep.DUPLICATE, 0
    if -window <= step < 0:
        return SeqStep.LATE, 0
    if step < 0 or step > window:
        return SeqStep.JUMP, 0
    return SeqStep.NEXT, step - 1
