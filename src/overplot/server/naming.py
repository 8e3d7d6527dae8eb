"""The names of the files the display writes: each selected test point's recording folder and
each maneuver's hard copy, with the hidden name a hard copy has while it is being written
(which ``reports`` never lists nor serves)."""

from __future__ import annotations

import time
from pathlib import Path

from overplot.report import ManeuverRecord, hard_copy_name

RECORDING_STAMP = "%Y%m%dT%H%M%SZ"  # UTC, sortable, no characters a file system refuses


def recording_folder(record_dir: Path, testpoint: str, *, at_s: float | None = None) -> Path:
    """The folder of a recording of ``testpoint`` started at ``at_s`` (Unix time, s; None:
    now): ``<UTC stamp>-<test point>`` in ``record_dir``."""
    stamp = time.strftime(RECORDING_STAMP, time.gmtime(at_s))
    return record_dir / f"{stamp}-{testpoint}"


def hard_copy_path(report_dir: Path, record: ManeuverRecord) -> Path:
    """Where the hard copy of the maneuver ``record`` goes in ``report_dir``."""
    return report_dir / hard_copy_name(record)


def partial_path(path: Path) -> Path:
    """The hidden name the hard copy ``path`` is written under until it is complete."""
    return path.with_name(f".{path.name}.part")
