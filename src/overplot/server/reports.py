"""The maneuvers' hard copies: the PDF files of the report folder, listed and served.

Only a plain file name is ever looked up, and only in the report folder itself: a name that is
not a plain file name (``overplot.paths.NAME_RULE`` ending in ``.pdf``: no path separator, no
leading dot, so never a hard copy still being written), or anything but a regular file of the
folder (a symbolic link, wherever it points, a folder, a device), is refused as not found.
Nothing else on the machine can be read through this module.
"""

from __future__ import annotations

import stat
from datetime import UTC, datetime
from os import stat_result
from pathlib import Path
from typing import Any

from overplot.paths import PathError, inside
from overplot.server.messages import RequestError


def _regular(folder: Path, name: str) -> tuple[Path, stat_result] | None:
    """The hard copy ``name`` of ``folder`` and its status, if it is a regular PDF file there
    (a symbolic link is never followed: ``lstat``)."""
    if not name.endswith(".pdf"):
        return None
    try:
        path = inside(folder, name)
        status = path.lstat()
    except (PathError, OSError):
        return None
    return (path, status) if stat.S_ISREG(status.st_mode) else None


def list_reports(folder: Path) -> list[dict[str, Any]]:
    """The PDFs of ``folder``, newest first: name, size in bytes, modified time (UTC ISO),
    and the URL the display serves each at."""
    if not folder.is_dir():
        return []
    found: list[tuple[float, dict[str, Any]]] = []
    for entry in folder.iterdir():
        regular = _regular(folder, entry.name)
        if regular is None:
            continue
        path, status = regular
        modified = datetime.fromtimestamp(status.st_mtime, UTC).isoformat(timespec="seconds")
        report = {
            "name": path.name,
            "size_bytes": status.st_size,
            "modified": modified,
            "url": f"/reports/{path.name}",
        }
        found.append((status.st_mtime, report))
    found.sort(key=lambda item: (-item[0], item[1]["name"]))
    return [report for _, report in found]


def report_path(folder: Path, name: str) -> Path:
    """The file of the hard copy ``name`` in ``folder``.

    Raises
    ------
    RequestError
        404 for any name that is not a regular PDF file of the folder (see the module
        docstring); the message never echoes more than the start of the name.
    """
    regular = _regular(folder, name)
    if regular is None:
        raise RequestError(f"no hard copy {name[:80]!r}", status=404)
    return regular[0].resolve()
