"""What a file's reader kept and what it rejected, and the one rule of a file mostly unusable.

Every file kind (``sources.KINDS``) follows the same policy (docs/channel-maps.md, "Frames
out of time order"): a frame whose source time is not later than the last one kept
(``time_not_increasing``: a duplicate or a step back), or not a number (``bad_time``), is
dropped and counted by its reason (the reasons of the live streams, docs/datagram.md); a
file in which more than ``MOSTLY_UNUSABLE`` of the frames were dropped, or that holds no
frame at all, is refused with one line saying how many and why.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from overplot.errors import DecodeError

TIME_NOT_INCREASING = "time_not_increasing"
"""A frame whose source time is not later than the last kept: a duplicate, or a step back."""
BAD_TIME = "bad_time"
"""A frame whose source time is NaN or infinite."""
MOSTLY_UNUSABLE = 0.5
"""A file of which more than this fraction of the frames were rejected is refused."""


@dataclass
class InputReport:
    """The frames a file held (``frames_read``) and those rejected, by reason; ``first`` says
    where the first rejected one was (a data row, a packet's byte offset)."""

    frames_read: int = 0
    rejected: Counter[str] = field(default_factory=Counter)
    first: str | None = None

    @property
    def frames_kept(self) -> int:
        return self.frames_read - sum(self.rejected.values())

    def to_dict(self) -> dict[str, Any]:
        """The metrics JSON's ``input``: ``{"frames_read": n, "rejected": {reason: count}}``."""
        return {"frames_read": self.frames_read, "rejected": dict(sorted(self.rejected.items()))}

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
    """Which samples of a time column to keep: finite, and later than every sample before
    (so later than the last kept); and the others counted by reason."""
    finite = np.isfinite(t)
    before = np.maximum.accumulate(np.where(finite, t, -np.inf))
    later = np.ones(t.shape, dtype=bool)
    later[1:] = t[1:] > before[:-1]
    keep = finite & later
    counts: Counter[str] = Counter()
    if not finite.all():
        counts[BAD_TIME] = int((~finite).sum())
    if not (later | ~finite).all():
        counts[TIME_NOT_INCREASING] = int((finite & ~later).sum())
    return keep, counts
