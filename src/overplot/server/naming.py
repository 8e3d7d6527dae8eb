"""The names of the files the display writes, by the one rule of ``report.hard_copy``: each
selected test point's session is ``<UTC start>-<test point>``, its recording folder claimed
under that name (the next free one if a session of the same second has it) and its hard
copies named after the session. No file of a session is ever replaced (``overplot.paths``).
"""

from __future__ import annotations

from pathlib import Path

from overplot.paths import claim_folder, inside
from overplot.report import hard_copy_name, session_name


def new_session(testpoint: str, record_dir: Path | None, *, at_s: float | None = None) -> str:
    """The name of a session of ``testpoint`` starting now (or at ``at_s``, Unix time, s);
    with a ``record_dir``, its recording folder is created there under that name."""
    name = session_name(testpoint, at_s=at_s)
    if record_dir is None:
        return name
    return recording_folder(record_dir, name).name


def recording_folder(record_dir: Path, session: str) -> Path:
    """The new, empty folder of the recording of ``session`` in ``record_dir`` (claimed: the
    next free name, ``-2``, ..., when one of the same name exists)."""
    return claim_folder(record_dir, session)


def hard_copy_path(report_dir: Path, session: str, number: int) -> Path:
    """The name wished for the hard copy of maneuver ``number`` of ``session`` in
    ``report_dir`` (the writer takes the next free one if it is taken)."""
    return inside(report_dir, hard_copy_name(session, number))
