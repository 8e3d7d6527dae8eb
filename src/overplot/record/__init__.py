"""Crash-safe recording of a session (``writer``), its log's typed entries (``log``), and
reading it back (``reader``)."""

from overplot.record.log import (
    PREROLL_S,
    Entry,
    EventEntry,
    HaltEntry,
    InitializeEntry,
    ManeuverEntry,
    MarkerEntry,
    MetaEntry,
    MetricsEntry,
    NewStreamEntry,
    Score,
    SessionEntry,
)
from overplot.record.reader import Recording, read_recording
from overplot.record.writer import Recorder

__all__ = [
    "PREROLL_S",
    "Entry",
    "EventEntry",
    "HaltEntry",
    "InitializeEntry",
    "ManeuverEntry",
    "MarkerEntry",
    "MetaEntry",
    "MetricsEntry",
    "NewStreamEntry",
    "Recorder",
    "Recording",
    "Score",
    "SessionEntry",
    "read_recording",
]
