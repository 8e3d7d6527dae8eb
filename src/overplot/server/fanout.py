"""Fan-out to viewers: each message is encoded once; every viewer has its own slots, so a slow
or stalled viewer skips to the latest data and never holds up the others.

A viewer holds

- a bounded queue of ``frame`` messages: when it is full the oldest is dropped (and
  counted), so a viewer that stops reading keeps at most ``max_frames`` messages;
- one latest-only slot per state message (``session``, ``history``, ``events``,
  ``status``): a newer message of a kind replaces the one not yet sent;
- a small queue of replies meant for it alone (``pong``, ``error``).

Its sender task (in the websocket handler) sends, each time it wakes: replies, then the
state slots in the order above, then the queued frames. A new ``session`` empties the
frame queue: frames of the session before are of no use any more.

Buffers between the server and a page's script (the socket's, the browser's own queue of
messages) are first in, first out: a page whose script is busy would read seconds-old
frames from them. So a viewer that acknowledges what it has taken (``ack``) is sent at most
``ACK_WINDOW`` frames beyond its acknowledgements; while it is behind, its frames wait here,
where only the newest are kept, and when it catches up it is sent the newest ones. A viewer
that never acknowledges (a plain websocket client) is sent everything.

Everything here runs in the server's event loop thread.
"""

from __future__ import annotations

import asyncio
from collections import deque
from collections.abc import Iterator

STATE_KINDS = ("session", "history", "events", "markers", "status", "quicklook")
MAX_REPLIES = 16
ACK_WINDOW = 8  # frames (0.2 s at 40 Hz) a viewer may have unacknowledged


class Viewer:
    """One viewer's slots (see the module's docstring)."""

    def __init__(self, ident: int, *, peer: str, max_frames: int) -> None:
        if max_frames < 1:
            raise ValueError(f"max_frames must be at least 1, got {max_frames}")
        self.ident = ident
        self.peer = peer
        self.max_frames = max_frames
        self.dropped = 0  # frame messages dropped because this viewer was behind
        self.sent = 0
        self.frames_sent = 0
        self.acked: int | None = None  # frames acknowledged; None: it never acknowledges
        self._frames: deque[bytes] = deque()
        self._state: dict[str, bytes] = {}
        self._replies: deque[bytes] = deque(maxlen=MAX_REPLIES)
        self._wake = asyncio.Event()

    @property
    def queued(self) -> int:
        return len(self._frames)

    def offer_frame(self, data: bytes) -> None:
        """Queue a frame message; never waits (the oldest goes when the queue is full)."""
        if len(self._frames) >= self.max_frames:
            self._frames.popleft()
            self.dropped += 1
        self._frames.append(data)
        self._wake.set()

    def offer_state(self, kind: str, data: bytes) -> None:
        """Replace the ``kind`` slot; a ``session`` also drops the frames still queued."""
        if kind not in STATE_KINDS:
            raise ValueError(f"unknown state kind {kind!r}; expected one of {STATE_KINDS}")
        if kind == "session":
            self._frames.clear()
            self._state.pop("history", None)
        self._state[kind] = data
        self._wake.set()

    def offer_reply(self, data: bytes) -> None:
        """A reply to this viewer alone (the oldest is dropped past ``MAX_REPLIES``)."""
        self._replies.append(data)
        self._wake.set()

    def drain(self) -> list[bytes]:
        """Take everything there is now, in sending order (an empty list when nothing)."""
        batch = list(self._take())
        self.sent += len(batch)
        return batch

    def ack(self, frames: int) -> None:
        """The viewer has taken ``frames`` frame messages so far (its first ``ack`` turns the
        window on).

        Raises
        ------
        ValueError
            When it acknowledges more frames than it was sent.
        """
        if frames > self.frames_sent:
            raise ValueError(f"acknowledged {frames} frames but {self.frames_sent} were sent")
        self.acked = max(frames, self.acked or 0)
        self._wake.set()

    async def next_batch(self) -> list[bytes]:
        """Wait until something is there; take all of it, in sending order."""
        while True:
            batch = self.drain()
            if batch:
                return batch
            self._wake.clear()
            await self._wake.wait()

    def _take(self) -> Iterator[bytes]:
        while self._replies:
            yield self._replies.popleft()
        for kind in STATE_KINDS:
            data = self._state.pop(kind, None)
            if data is not None:
                yield data
        if self.acked is None:
            while self._frames:
                self.frames_sent += 1
                yield self._frames.popleft()
            return
        room = ACK_WINDOW - (self.frames_sent - self.acked)
        if room <= 0 or not self._frames:
            return
        while len(self._frames) > room:  # behind: skip to the newest
            self._frames.popleft()
            self.dropped += 1
        while self._frames:
            self.frames_sent += 1
            yield self._frames.popleft()


class Broadcaster:
    """The viewers connected now; offers every message to each of them.

    Parameters
    ----------
    max_frames
        Each viewer's frame queue bound: 8 frames is 0.2 s at 40 Hz, so a viewer that falls
        behind is never more than that behind once it reads again.
    """

    def __init__(self, *, max_frames: int = 8) -> None:
        self.max_frames = max_frames
        self._viewers: dict[int, Viewer] = {}
        self._next_id = 1
        self._state: dict[str, bytes] = {}  # the latest of each state kind, for new viewers

    def __len__(self) -> int:
        return len(self._viewers)

    def __iter__(self) -> Iterator[Viewer]:
        return iter(list(self._viewers.values()))

    def join(self, *, peer: str, history: bytes | None = None) -> Viewer:
        """A new viewer, primed with the latest session, events and status and ``history``."""
        viewer = Viewer(self._next_id, peer=peer, max_frames=self.max_frames)
        self._next_id += 1
        for kind in STATE_KINDS:
            data = history if kind == "history" else self._state.get(kind)
            if data is not None:
                viewer.offer_state(kind, data)
        self._viewers[viewer.ident] = viewer
        return viewer

    def leave(self, viewer: Viewer) -> None:
        self._viewers.pop(viewer.ident, None)

    def frame(self, data: bytes) -> None:
        """Offer one encoded frame message to every viewer."""
        for viewer in self._viewers.values():
            viewer.offer_frame(data)

    def state(self, kind: str, data: bytes) -> None:
        """Offer one encoded state message to every viewer (and keep it for new ones)."""
        if kind == "history":
            raise ValueError("history is per viewer: give it to join()")
        self._state[kind] = data
        for viewer in self._viewers.values():
            viewer.offer_state(kind, data)

    def stats(self) -> list[dict[str, object]]:
        """Per viewer: peer, frames queued, sent and dropped."""
        return [
            {
                "id": v.ident,
                "peer": v.peer,
                "queued": v.queued,
                "sent": v.sent,
                "dropped": v.dropped,
            }
            for v in self._viewers.values()
        ]
