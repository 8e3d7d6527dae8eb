"""What a file's reader kept and what it rejected, and the one rule of a file mostly unusable.

Every file kind (``sources.KINDS``) follows the same policy (docs/channel-maps.md, "Frames
out of time order"): a frame whose source time is not later than the last one kept
(``time_not_increasing``: a duplicate or a step back), or not a number (``bad_time``), is
dropped and counted by its reason (the reasons of the live streams, docs/datagram.md); a
file in which more than ``MOSTLY_UNUSABLE`` of the frames were dropped, or that holds no
frame at all, is refused with one line saying how many and why.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from overplot.errors import DecodeError
from overplot.telemetry.continuity import Continuity

TIME_NOT_INCREASING = "time_not_increasing"
"""A frame whose source time is not later than the last kept (a duplicate, or a step back)
and that does not start a new stream (``continuity``: far behind, confirmed by the next)."""
BAD_TIME = "bad_time"
"""A frame whose source time is NaN or infinite."""
MOSTLY_UNUSABLE = 0.5
"""A file of which more than this fraction of the frames were rejected is refused."""


@dataclass
class InputReport:
    """The frames a file held (``frames_read``) and those rejected, by reason; ``first`` says
    where the first rejected one was (a data row, a packet's byte offset); ``notes``, what the
    reader tolerated and says so (a Chapter 10 setup record's repeated attributes)."""

    frames_read: int = 0
    rejected: Counter[str] = field(default_factory=Counter)
    first: str | None = None
    notes: list[str] = field(default_factory=list)

    @property
    def frames_kept(self) -> int:
        return self.frames_read - sum(self.rejected.values())

    def to_dict(self) -> dict[str, Any]:
        """The metrics JSON's ``input``: ``{"frames_read": n, "rejected": {reason: count}}``,
        and ``"notes": [...]`` when the reader has any."""
        document: dict[str, Any] = {
            "frames_read": self.frames_read,
            "rejected": dict(sorted(self.rejected.items())),
        }
        if self.notes:
            document["notes"] = list(self.notes)
        return document

    def describe(self) -> str:
        """One line: ``880 frames read, 876 rejected (time_not_increasing 876; first at ...)``."""
        bad = sum(self.rejected.values())
        if not bad:
            return f"{self.frames_read} frames read, none rejected"
        reasons = ", ".join(f"{k} {v}" for k, v in sorted(self.rejected.items()))
        where = f"; the first {self.first}" if self.first else ""
        return f"{self.frames_read} frames read, {bad} rejected ({reasons}{where})"

    def check(self, what: str) -> None:
        """Refuse a file that holds no frame, or of which most frames were rejected.

        Raises
        ------
        DecodeError
            Reason ``empty`` or ``mostly_rejected``, naming ``what`` and the counts.
        """
        if self.frames_read == 0:
            raise DecodeError(f"{what}: no frames in the file", reason="empty")
        if sum(self.rejected.values()) > MOSTLY_UNUSABLE * self.frames_read:
            raise DecodeError(
                f"{what}: {self.describe()}: more than {MOSTLY_UNUSABLE:.0%} of the file is "
                "unusable (frames out of time order or duplicated)",
                reason="mostly_rejected",
            )


def in_time_order(t: NDArray[np.float64]) -> tuple[NDArray[np.bool_], Counter[str]]:
    """Which samples of a time column to keep, as a live stream's would be kept
    (``continuity.Continuity``): finite, and later than the last kept, or the start of a new
    stream (a file of two recordings back to back); the others counted by reason."""
    continuity = Continuity()
    keep = np.zeros(t.shape, dtype=bool)
    counts: Counter[str] = Counter()
    for i, t_s in enumerate(t.tolist()):
        if not math.isfinite(t_s):
            counts[BAD_TIME] += 1
        elif continuity.judge(t_s).taken:
            keep[i] = True
        else:
            counts[TIME_NOT_INCREASING] += 1
    return keep, counts
