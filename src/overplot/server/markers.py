"""The engineers' markers of the selected test point's session: a moment of source time named
by a short text, dropped by an engineer (``control``'s ``marker``), sent to every viewer at
once (the ``markers`` message), written into the recording as an action (``record.log``
``MarkerEntry``) and onto the hard copy of the maneuver it falls in."""

from __future__ import annotations

import math

from overplot.record import MarkerEntry, Recorder
from overplot.record.log import MAX_MARKER_CHARS
from overplot.server import messages
from overplot.server.messages import RequestError
from overplot.server.viewer_feed import ViewerFeed


class Markers:
    """The markers dropped since the test point was selected, in the order dropped."""

    def __init__(self, feed: ViewerFeed) -> None:
        self.feed = feed
        self.entries: list[MarkerEntry] = []

    def clear(self) -> None:
        """A new session: the markers so far were of the old one."""
        self.entries = []
        self.feed.markers(messages.markers(self.entries))

    def drop(self, t_s: float | None, text: str, recorder: Recorder | None) -> MarkerEntry:
        """Mark source time ``t_s`` with ``text``; every viewer is told at once.

        Raises
        ------
        RequestError
            409 with no time (no flight data yet); 400 for a time that is not a finite
            number, or a text empty, over ``MAX_MARKER_CHARS`` characters or with control
            characters.
        """
        if t_s is None:
            raise RequestError("no flight data yet: a marker needs a time", status=409)
        text = text.strip()
        if not math.isfinite(t_s):
            raise RequestError(f"t_s must be a finite source time, got {t_s!r}")
        if not text or len(text) > MAX_MARKER_CHARS or not text.isprintable():
            raise RequestError(
                f"a marker's text is 1 to {MAX_MARKER_CHARS} printable characters, "
                f"got {text[:20]!r}"
            )
        marker = MarkerEntry(t=float(t_s), text=text)
        self.entries.append(marker)
        if recorder is not None:
            recorder.write(marker)
        self.feed.markers(messages.markers(self.entries))
        return marker

    def within(self, t_start: float, t_end: float) -> list[MarkerEntry]:
        """The markers in a maneuver from ``t_start`` to ``t_end`` or its pre-roll, in time
        order (the hard copy's)."""
        return sorted((m for m in self.entries if m.within(t_start, t_end)), key=lambda m: m.t)
