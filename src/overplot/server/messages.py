"""What goes over the wire to viewers: the messages, encoded once (what viewers and
operators send in is checked by ``incoming``).

Every message to a viewer is one JSON object with a ``type``, sent as a binary websocket
frame of UTF-8 bytes, so that one ``bytes`` object is made per message and the same bytes
go to every viewer (a text frame would be re-encoded per connection). The types:

``session``
    What is being compared: test point, models, channels (name, title, unit, which sources
    predict it, tolerance, the card's ``limits`` drawn on its panel: ``{min, max}``, absolute,
    a surface's travel on its own column and its rate limit on its rate column), sources,
    whether and when it was initialized, the trim, and the ``derived`` channels (name,
    expression) the display computes.
``frame``
    One display sample: ``t`` (s, source time of the model tick, or of the telemetry frame
    before initialize), ``src`` (s, source time of the telemetry frame that completed it),
    ``init``, ``m`` (maneuver number, 0 outside one), ``b`` (bridged across a dropout),
    ``flight`` (one value per session channel, measured minus trim once initialized,
    absolute before), ``pred`` (``{source: [value per channel]}``) and ``w`` (the tolerance
    band's half-width per channel). ``null`` marks a value that is missing.
``history``
    ``frames``: the recent ``frame`` messages, oldest first, for a viewer that just joined.
``events``
    ``events``: the detector events of the session (kind, channel, t_start, t_end, detail).
``quicklook``
    ``maneuver`` (its number), ``lines`` (the text), ``verdicts`` (per compared channel:
    ``channel``, ``source``, ``verdict``, ``excited``, ``tic`` (null where not excited),
    ``noise_rms``), and what the pictures are drawn from (``report.quick_look.QuickLook``):
    ``axis``, ``input``, ``channel``, ``modes`` (per source: ``source``, ``wn_radps``,
    ``zeta``, ``wn_sigma_radps``, ``zeta_sigma``, ``method``, ``quality``, the upper pole
    ``re_radps``, ``im_radps`` with ``re_sigma_radps``, ``im_sigma_radps``, and
    ``roll_pole_radps``; sigmas null where the method gives none), ``modes_note`` (why there
    are none) and ``identification`` (``identified``, ``note``, ``derivatives``: ``name``,
    ``card``, ``estimate``, ``bound_2sigma``, ``moved``; ``verdict``): the quick look of a
    maneuver that ended, once the printer has worked it out.
``markers``
    ``markers``: the engineers' markers of the session (``t_s``, ``text``), in the order
    dropped.
``status``
    The body of ``GET /api/status``.
``pong`` / ``error``
    Replies to one viewer: the echo of its ``ping``, or why its message was refused.

Viewers may send ``{"type": "ping", "id": <int>}`` (answered with ``pong``) and
``{"type": "ack", "frames": <int>}``: how many ``frame`` messages of this connection the viewer
has taken so far. A viewer that acknowledges gets at most ``fanout.ACK_WINDOW`` frames ahead
of its acknowledgements (see ``fanout``); one that never does is sent everything. Anything
else is refused with an ``error`` and the connection stays open.

Each message is built here, by the function of its name (``session``, ``frame``, ``events``,
``quicklook``, ``markers``, ``status``, ``pong``, ``error``; ``history`` from frames already
encoded).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from typing import Any

from overplot.channels import surface_rate
from overplot.compare.detectors import Event
from overplot.compare.session import ComparisonSession, PairedFrame
from overplot.errors import OverplotError
from overplot.lti.card import SurfaceLimits, Tolerance
from overplot.record.log import MarkerEntry
from overplot.server.channel_catalog import TITLES
from overplot.units import unit_of

DECIMALS = 5  # telemetry is float32 (about 7 significant digits); 5 decimals keep all that shows


class RequestError(OverplotError, ValueError):
    """A request or viewer message that is refused: ``status`` is the HTTP status to answer
    and the message is the one line that says why."""

    def __init__(self, message: str, *, status: int = 400) -> None:
        super().__init__(message)
        self.status = status


def encode(message: Mapping[str, Any]) -> bytes:
    """One message as compact UTF-8 JSON (non-finite numbers must already be ``None``)."""
    return json.dumps(message, separators=(",", ":"), allow_nan=False).encode()


def number(value: float) -> float | None:
    """A value for the wire: rounded to ``DECIMALS``, ``None`` when missing or not finite."""
    return round(value, DECIMALS) if math.isfinite(value) else None


def values(row: Mapping[str, float], channels: Sequence[str]) -> list[float | None]:
    """``row``'s values in ``channels`` order; ``None`` where a channel is absent."""
    out: list[float | None] = []
    for channel in channels:
        value = row.get(channel)
        out.append(None if value is None else number(value))
    return out


# -- what goes out ---------------------------------------------------------------------------
def session(
    *,
    epoch: int,
    compared: ComparisonSession | None,
    channels: Sequence[str],
    testpoints: Sequence[str],
    dt_s: float,
    trim: Mapping[str, float],
    titles: Mapping[str, str] | None = None,
    derived: Sequence[Mapping[str, str]] = (),
) -> dict[str, Any]:
    """The ``session`` message (a dict: ``GET /api/session`` answers it too): what is
    ``compared`` (None: no test point selected), the display's ``channels`` in order (the
    ``titles`` of those that are not standard), the ``trim`` the values are measured from
    (sent only once initialized) and the ``derived`` channels' definitions."""
    tolerances: dict[str, Tolerance] = {}
    limits: dict[str, SurfaceLimits] = {}
    predicted: dict[str, list[str]] = {}
    models = []
    if compared is not None:
        for card in compared.cards.values():
            tolerances |= card.tolerances
            limits |= card.limits
            models.append(
                {
                    "axis": card.axis,
                    "drive": card.drive,
                    "order": card.model.order,
                    "inputs": list(card.model.inputs),
                }
            )
        for predictor in compared.predictors:
            for c in predictor.outputs:
                predicted.setdefault(c, []).append(predictor.source)
    initialized = compared is not None and compared.t_init is not None
    return {
        "type": "session",
        "epoch": epoch,
        "testpoint": compared.testpoint if compared else None,
        "testpoints": list(testpoints),
        "condition": next(iter(compared.cards.values())).condition if compared else {},
        "models": models,
        "sources": list(compared.sources) if compared else [],
        "dt_s": dt_s,
        "channels": columns(channels, tolerances, predicted, limits=limits, titles=titles),
        "initialized": initialized,
        "t_init": compared.t_init if compared else None,
        "trim": {c: number(v) for c, v in trim.items()} if initialized else {},
        "derived": [dict(d) for d in derived],
    }


def columns(
    channels: Sequence[str],
    tolerances: Mapping[str, Tolerance],
    predicted: Mapping[str, Sequence[str]],
    *,
    limits: Mapping[str, SurfaceLimits] | None = None,
    titles: Mapping[str, str] | None = None,
) -> list[dict[str, Any]]:
    """The ``session`` message's ``channels``: name, title (``titles`` of those that are not
    standard), unit, sources, tolerance, and the card's ``limits`` drawn on it."""
    drawn = column_limits(limits or {})
    out = []
    for c in channels:
        unit = unit_of(c)
        tol = tolerances.get(c)
        out.append(
            {
                "name": c,
                "title": TITLES.get(c) or (titles or {}).get(c, c),
                "unit": unit.label if unit is not None else "",
                "predicted": list(dict.fromkeys(predicted.get(c, []))),
                "tolerance": None if tol is None else {"abs": tol.abs, "rel": tol.rel},
                "limits": drawn.get(c),
            }
        )
    return out


def column_limits(limits: Mapping[str, SurfaceLimits]) -> dict[str, dict[str, float]]:
    """The card's limits by the column they are drawn on: each surface's travel on its own
    column (``min``, ``max`` in its unit), its rate limit on its rate column (± ``rate_dps``,
    ``channels.surface_rate``)."""
    out: dict[str, dict[str, float]] = {}
    for surface, lim in limits.items():
        out[surface] = {"min": lim.min, "max": lim.max}
        if lim.rate_dps is not None and math.isfinite(lim.rate_dps):
            out[surface_rate(surface)] = {"min": -lim.rate_dps, "max": lim.rate_dps}
    return out


def frame(
    *,
    src_s: float,
    initialized: bool,
    channels: Sequence[str],
    flight: Mapping[str, float],
    tick: PairedFrame | None = None,
) -> bytes:
    """One ``frame`` message: ``flight`` in ``channels`` order, and with a model ``tick`` its
    time, maneuver, bridging, each source's predictions and the tolerance bands (half-widths);
    without one (a telemetry frame at ``src_s``) ``pred`` and ``w`` are empty."""
    return encode(
        frame_object(
            t_s=src_s if tick is None else tick.t_s,
            src_s=src_s,
            initialized=initialized,
            maneuver=0 if tick is None else tick.maneuver,
            bridged=False if tick is None else tick.bridged,
            flight=values(flight, channels),
            pred={}
            if tick is None
            else {s: values(v, channels) for s, v in tick.predicted.items()},
            w=[] if tick is None else values(tick.bands, channels),
        )
    )


def frame_object(
    *,
    t_s: float,
    src_s: float,
    initialized: bool,
    maneuver: int,
    bridged: bool,
    flight: list[float | None],
    pred: Mapping[str, list[float | None]],
    w: list[float | None],
) -> dict[str, Any]:
    """The one form of a ``frame`` message (live, and read back from a recording)."""
    return {
        "type": "frame",
        "t": round(t_s, 6),
        "src": round(src_s, 6),
        "init": initialized,
        "m": maneuver,
        "b": bridged,
        "flight": flight,
        "pred": dict(pred),
        "w": w,
    }


def events(shown: Sequence[Event]) -> bytes:
    """The ``events`` message of the events ``shown``."""
    return encode(
        {
            "type": "events",
            "events": [
                {
                    "kind": e.kind,
                    "channel": e.channel,
                    "t_start": number(e.t_start),
                    "t_end": None if e.t_end is None else number(e.t_end),
                    "detail": e.detail,
                }
                for e in shown
            ],
        }
    )


def quicklook(
    maneuver: int,
    lines: Sequence[str],
    verdicts: Sequence[Mapping[str, Any]] = (),
    found: Mapping[str, Any] | None = None,
) -> bytes:
    """The ``quicklook`` message of maneuver number ``maneuver``: its text ``lines``, the
    channels' ``verdicts`` (``report.maneuver.verdicts``) and the modes and identification
    ``found`` (``report.quick_look.QuickLook.as_message``); non-finite numbers are null."""
    return encode(
        {
            "type": "quicklook",
            "maneuver": maneuver,
            "lines": list(lines),
            "verdicts": [dict(v) for v in verdicts],
            **_finite(dict(found or {})),
        }
    )


def markers(shown: Sequence[MarkerEntry]) -> bytes:
    """The ``markers`` message of the markers ``shown``."""
    return encode({"type": "markers", "markers": [m.to_dict() for m in shown]})


def _finite(value: Any) -> Any:
    """``value`` with every non-finite float made null (JSON has no NaN); not rounded, a
    derivative's bound may be far below ``DECIMALS``."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, Mapping):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    return value


def status(body: Mapping[str, Any]) -> bytes:
    """The ``status`` message: the body of ``GET /api/status`` with its ``type``."""
    return encode({"type": "status", **body})


def history(frames: Sequence[bytes]) -> bytes:
    """The ``history`` message made of already-encoded ``frame`` messages, not re-encoded."""
    return b'{"type":"history","frames":[' + b",".join(frames) + b"]}"


def pong(ident: int, *, server_time_s: float) -> bytes:
    """The reply to a viewer's ``ping`` ``ident``, with the server's wall clock (Unix s)."""
    return encode({"type": "pong", "id": ident, "server_time": server_time_s})


def error(text: str) -> bytes:
    """Why a viewer's message was refused."""
    return encode({"type": "error", "message": text})
