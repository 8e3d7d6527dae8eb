"""The bus's names, all here (docs/bus.md): one JetStream stream per telemetry stream, its
subjects one a kind of viewer message, and the engine's control requests.

- ``overplot.<stream>.<kind>`` for each of ``KINDS``: the viewer messages the engine's
  ``ViewerFeed`` emits (``session``, ``frames`` before a model tick, ``paired`` with one,
  ``events``, ``hardcopies`` the quick look of a printed maneuver, ``markers`` the engineers'
  markers), ``maneuvers`` the engine's maneuver history (``server/bus_maneuvers.py``),
  ``status`` the engine's half of ``/api/status``, and ``raw`` every telemetry frame the
  engine took, as the overplot datagram (schema announcements among them: ``bus.replay``);
  kept in the stream ``OVERPLOT_<STREAM>`` for ``HISTORY_S``.
- ``overplot.<stream>.control.<action>``, one an operator's action (``server/control.py``
  lists them; the engine refuses one it does not know): requests to the engine, answered,
  never stored (the stream's subjects are one token deep, these are two); and
  ``overplot.<stream>.query.<what>``, questions any display may ask (a maneuver's traces).
"""

from __future__ import annotations

import re

from overplot.errors import OverplotError

KINDS = (
    "session",
    "frames",
    "paired",
    "events",
    "maneuvers",
    "hardcopies",
    "markers",
    "status",
    "raw",
)
HISTORY_S = 300.0  # how long the stream keeps what was published (``--history-s``)
DEFAULT_STREAM = "demo"
STREAM_PREFIX = "OVERPLOT_"  # of every JetStream stream the engines make
_NAME = re.compile(r"^[A-Za-z0-9_-]{1,64}$")  # one subject token, and a stream name


class BusNameError(OverplotError, ValueError):
    """A stream name that cannot be a subject token."""


def check_stream(name: str) -> str:
    """``name`` when it can name a stream (letters, digits, ``_`` and ``-``)."""
    if not _NAME.match(name):
        raise BusNameError(f"stream name {name!r}: use letters, digits, '_' and '-' (at most 64)")
    return name


def stream_name(stream: str) -> str:
    """The JetStream stream of ``stream``: ``OVERPLOT_<STREAM>``."""
    return STREAM_PREFIX + check_stream(stream).upper().replace("-", "_")


def report_bucket(stream: str) -> str:
    """The JetStream Object Store bucket of ``stream``'s hard copies: named as its stream."""
    return stream_name(stream)


def subject(stream: str, kind: str) -> str:
    if kind not in KINDS:
        raise ValueError(f"unknown kind {kind!r}; expected one of {KINDS}")
    return f"overplot.{check_stream(stream)}.{kind}"


def subjects(stream: str) -> list[str]:
    """Every subject the stream keeps."""
    return [subject(stream, kind) for kind in KINDS]


def every_kind(stream: str) -> str:
    """The wildcard of the stream's subjects (not the control ones)."""
    return f"overplot.{check_stream(stream)}.*"


def kind_of(subject_name: str) -> str:
    """The kind of a stream subject (its last token)."""
    return subject_name.rsplit(".", 1)[-1]


def stream_of(subject_name: str) -> str | None:
    """The stream of a subject ``overplot.<stream>...`` (None: not one of ours)."""
    parts = subject_name.split(".")
    if len(parts) < 3 or parts[0] != "overplot" or not _NAME.match(parts[1]):
        return None
    return parts[1]


def query_subject(stream: str, what: str) -> str:
    """A question any display may ask the engine (``overplot.<stream>.query.<what>``)."""
    if what != "*" and not _NAME.match(what):
        raise ValueError(f"query {what!r} cannot be a subject token")
    return f"overplot.{check_stream(stream)}.query.{what}"


def control_subject(stream: str, action: str) -> str:
    if action != "*" and not _NAME.match(action):
        raise ValueError(f"action {action!r} cannot be a subject token")
    return f"overplot.{check_stream(stream)}.control.{action}"
