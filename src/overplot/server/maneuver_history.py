"""The session's maneuvers as the page's history lists them (``GET /api/maneuvers``), and one
of them read back from the recording for the page to draw beside the live view
(``GET /api/maneuvers/{session}/{number}``), in the wire format of the live frames.

A row is taken when the maneuver ends (``LiveSession``): its number, test point, times, each
compared channel's verdict (``report.maneuver.verdicts``, the metrics JSON's) and its hard
copy's link once the printer has written it."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from concurrent.futures import Future
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from overplot.errors import RecordingError
from overplot.lti.card import Tolerance
from overplot.paths import PathError, inside
from overplot.record import read_recording
from overplot.report import ManeuverRecord, verdicts
from overplot.report.maneuver import from_recording
from overplot.server import messages
from overplot.server.messages import RequestError, number, values
from overplot.server.printer import Printed


@dataclass(frozen=True)
class Row:
    """One maneuver of the history, and the printer's job of its hard copy."""

    session: str  # the recording's folder (``naming.new_session``)
    number: int
    testpoint: str
    t_start_s: float
    t_end_s: float
    halted_by: str
    verdicts: tuple[dict[str, Any], ...]
    job: Future[Printed] | None

    def to_dict(self, recorded: bool) -> dict[str, Any]:
        done = self.job is not None and self.job.done() and self.job.exception() is None
        path = self.job.result()[0] if done and self.job is not None else None
        return {
            "session": self.session,
            "number": self.number,
            "testpoint": self.testpoint,
            "t_start_s": number(self.t_start_s),
            "t_end_s": number(self.t_end_s),
            "halted_by": self.halted_by,
            "verdicts": [dict(v) for v in self.verdicts],
            "report": None if path is None else f"/reports/{path.name}",
            "frames": f"/api/maneuvers/{self.session}/{self.number}" if recorded else None,
        }


class ManeuverHistory:
    """The maneuvers that ended since the server started, oldest first."""

    def __init__(self, record_dir: Path | None) -> None:
        self.record_dir = record_dir
        self.rows: list[Row] = []

    def add(self, session: str, record: ManeuverRecord, job: Future[Printed] | None) -> None:
        self.rows.append(
            Row(
                session=session,
                number=record.number,
                testpoint=record.testpoint,
                t_start_s=record.t_start,
                t_end_s=record.t_end,
                halted_by=record.halted_by,
                verdicts=tuple(verdicts(record)),
                job=job,
            )
        )

    def printed(self) -> list[Path]:
        """The hard copies written so far, oldest first."""
        jobs = [r.job for r in self.rows if r.job is not None and r.job.done()]
        return [p for j in jobs if j.exception() is None and (p := j.result()[0]) is not None]

    def listing(self) -> list[dict[str, Any]]:
        """The body's ``maneuvers``: each row's fields (``Row.to_dict``)."""
        return [r.to_dict(self.record_dir is not None) for r in self.rows]

    def frames(self, session: str, maneuver: int) -> bytes:
        """``{"session": <session message>, "history": <history message>}`` of maneuver
        ``maneuver`` of the recording ``session``, read back from it.

        Raises
        ------
        RequestError
            404 when nothing is recorded, or there is no such recording or maneuver; 409 when
            the recording does not hold the maneuver's frames yet (written at the next flush).
        """
        if self.record_dir is None:
            raise RequestError("this server records nothing (no record folder)", status=404)
        try:
            folder = inside(self.record_dir, session)
            record = from_recording(read_recording(folder), maneuver)
        except (PathError, FileNotFoundError, KeyError) as exc:
            raise RequestError(
                f"no recorded maneuver {maneuver} of {session[:80]!r}: {exc}", status=404
            ) from None
        except RecordingError as exc:
            raise RequestError(str(exc), status=409) from None
        return maneuver_view(record)


def maneuver_view(record: ManeuverRecord) -> bytes:
    """A recorded maneuver as the page takes a live one: its ``session`` and ``history``."""
    channels = list(record.flight)
    predicted: dict[str, list[str]] = {}
    for source, per in record.predicted.items():
        for c in per:
            predicted.setdefault(c, []).append(source)
    tolerances: dict[str, Tolerance] = {}
    for card in record.cards.values():
        tolerances |= card.tolerances
    session = session_message(
        testpoint=record.testpoint,
        channels=channels,
        sources=list(record.predicted),
        tolerances=tolerances,
        predicted=predicted,
        trim=record.trim,
    )
    frames = []
    for i, t_s in enumerate(record.t):
        frames.append(
            recorded_frame(
                t_s=float(t_s),
                maneuver=record.number,
                flight={c: float(v[i]) for c, v in record.flight.items()},
                predicted={
                    s: {c: float(v[i]) for c, v in per.items()}
                    for s, per in record.predicted.items()
                },
                bands=record.tolerances,
                channels=channels,
            )
        )
    return (
        b'{"maneuver":'
        + str(record.number).encode()
        + b',"session":'
        + messages.encode(session)
        + b',"history":'
        + messages.history(frames)
        + b"}"
    )


def session_message(
    *,
    testpoint: str,
    channels: Sequence[str],
    sources: Sequence[str],
    tolerances: Mapping[str, Tolerance],
    predicted: Mapping[str, Sequence[str]],
    trim: Mapping[str, float],
) -> dict[str, Any]:
    """The ``session`` message of a maneuver read back from a recording:
    initialized, its values measured from ``trim``; the rest as a live one's."""
    return {
        "type": "session",
        "epoch": 0,
        "testpoint": testpoint,
        "testpoints": [testpoint],
        "condition": {},
        "models": [],
        "sources": list(sources),
        "dt_s": 0.0,
        "channels": messages.columns(channels, tolerances, predicted),
        "initialized": True,
        "t_init": None,
        "trim": {c: number(v) for c, v in trim.items()},
    }


def recorded_frame(
    *,
    t_s: float,
    maneuver: int,
    flight: Mapping[str, float],
    predicted: Mapping[str, Mapping[str, float]],
    bands: Mapping[str, float],
    channels: Sequence[str],
) -> bytes:
    """One ``frame`` message of a maneuver read back from a recording: a model tick, its
    values in ``channels`` order."""
    return messages.encode(
        messages.frame_object(
            t_s=t_s,
            src_s=t_s,
            initialized=True,
            maneuver=maneuver,
            bridged=False,
            flight=values(flight, channels),
            pred={s: values(v, channels) for s, v in predicted.items()},
            w=values(bands, channels),
        )
    )
