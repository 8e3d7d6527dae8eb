"""What the live session sends its viewers: each frame message once, kept in the history ring
for viewers who join later; the events when they change; a new ``session`` message (a new
epoch) when the columns or the meaning of the values change."""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Protocol

from overplot.compare.detectors import Event
from overplot.server import messages
from overplot.server.fanout import Broadcaster

HISTORY_S = 60.0  # the longest window a viewer may choose
FRAME_PERIOD_S = 0.025  # the ring holds HISTORY_S of frames at 40 frames/s
MAX_EVENTS_SENT = 200


class FeedSink(Protocol):
    """Somewhere else the feed's messages go, as encoded (the bus: ``bus_engine``); ``kind``
    is a ``bus.subjects.KINDS``: ``session``, ``frames``, ``paired``, ``events``,
    ``hardcopies``, ``markers``."""

    def publish(self, kind: str, data: bytes) -> None: ...


class ViewerFeed:
    """The messages to ``viewers`` (``fanout``) and to the ``sinks``, and the ring a joining
    viewer starts from. A bus-fed display's feed is given the engine's messages, as they
    were encoded, by ``receive``."""

    def __init__(self, viewers: Broadcaster, sinks: Sequence[FeedSink] = ()) -> None:
        self.viewers = viewers
        self.sinks = list(sinks)
        self.epoch = 0
        self.session_message: bytes | None = None  # the latest of each, as sent
        self.events_message: bytes | None = None
        self._ring: deque[bytes] = deque(maxlen=round(HISTORY_S / FRAME_PERIOD_S))
        self._events_sent = 0
        self._open_events: list[Event] = []

    def new_epoch(self, describe: Callable[[int], Mapping[str, Any]]) -> None:
        """The viewers start their traces again: ``describe(epoch)`` is the ``session``
        message of the new epoch."""
        self.epoch += 1
        self._session(messages.encode(describe(self.epoch)))

    def frame(self, data: bytes, *, paired: bool = False) -> None:
        """One ``frame`` message (``messages.frame``; ``paired``: of a model tick), to every
        viewer and into the ring."""
        self._ring.append(data)
        self.viewers.frame(data)
        self._publish("paired" if paired else "frames", data)

    def quicklook(self, data: bytes) -> None:
        """The ``quicklook`` message of a maneuver printed."""
        self.viewers.state("quicklook", data)
        self._publish("hardcopies", data)

    def markers(self, data: bytes) -> None:
        """The ``markers`` message: every marker of the session so far."""
        self.viewers.state("markers", data)
        self._publish("markers", data)

    def refresh(self) -> None:
        """The session and events messages again, to the sinks alone (a bus keeps them for a
        while only; ``receive`` knows them for the same)."""
        for kind, data in (("session", self.session_message), ("events", self.events_message)):
            if data is not None:
                self._publish(kind, data)

    def receive(self, kind: str, data: bytes) -> None:
        """A message of ``kind`` (a sink's) that another feed encoded, given on unchanged; a
        ``session`` the same as the current one (``refresh``) is not a new epoch."""
        if kind == "session":
            if data != self.session_message:
                self._session(data)
        elif kind in ("frames", "paired"):
            self.frame(data, paired=kind == "paired")
        elif kind == "events":
            self._events(data)
        elif kind == "hardcopies":
            self.quicklook(data)
        elif kind == "markers":
            self.markers(data)

    def _session(self, data: bytes) -> None:
        self._ring.clear()
        self.session_message = data
        self.viewers.state("session", data)
        self._publish("session", data)

    def _events(self, data: bytes) -> None:
        self.events_message = data
        self.viewers.state("events", data)
        self._publish("events", data)

    def _publish(self, kind: str, data: bytes) -> None:
        for sink in self.sinks:
            sink.publish(kind, data)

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
        self._events(messages.events(list(events)[-MAX_EVENTS_SENT:]))
