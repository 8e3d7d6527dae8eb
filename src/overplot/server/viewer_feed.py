"""What the live session sends its viewers: each frame message once, kept in the history ring
for viewers who join later; the events when they change; a new ``session`` message (a new
epoch) when the columns or the meaning of the values change."""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from overplot.compare.detectors import Event
from overplot.server import messages
from overplot.server.fanout import Broadcaster

HISTORY_S = 60.0  # the longest window a viewer may choose
FRAME_PERIOD_S = 0.025  # the ring holds HISTORY_S of frames at 40 frames/s
MAX_EVENTS_SENT = 200


class ViewerFeed:
    """The messages to ``viewers`` (``fanout``) and the ring a joining viewer starts from."""

    def __init__(self, viewers: Broadcaster) -> None:
        self.viewers = viewers
        self.epoch = 0
        self._ring: deque[bytes] = deque(maxlen=round(HISTORY_S / FRAME_PERIOD_S))
        self._events_sent = 0
        self._open_events: list[Event] = []

    def new_epoch(self, describe: Callable[[int], Mapping[str, Any]]) -> None:
        """The viewers start their traces again: ``describe(epoch)`` is the ``session``
        message of the new epoch."""
        self.epoch += 1
        self._ring.clear()
        self.viewers.state("session", messages.encode(describe(self.epoch)))

    def frame(self, data: bytes) -> None:
        """One ``frame`` message (``messages.frame``), to every viewer and into the ring."""
        self._ring.append(data)
        self.viewers.frame(data)

    def history(self) -> bytes:
        """The ``history`` message for a viewer that joins now."""
        return messages.history(list(self._ring))

    def forget_events(self) -> None:
        """A new session: the events sent so far are not its own."""
        self._events_sent = 0
        self._open_events = []

    def events(self, events: Sequence[Event], *, force: bool = False) -> None:
        """The ``events`` message, when an event opened or closed since the last (or ``force``)."""
        closed = any(e.t_end is not None for e in self._open_events)
        if not force and len(events) == self._events_sent and not closed:
            return
        self._events_sent = len(events)
        self._open_events = [e for e in events if e.t_end is None]
        self.viewers.state("events", messages.events(list(events)[-MAX_EVENTS_SENT:]))
