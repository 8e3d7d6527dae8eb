"""Files in a folder: the rule for a name that becomes part of a file name, the one join of a
folder and a name that refuses an escape, the claiming of a name that is free, and writing a
file whole or not at all.

A test point's name becomes the name of model cards, recordings and hard copies, so it is held
to ``NAME_RULE``: a plain file-name part, never a path. Every file a session writes is new: a
folder is claimed by ``mkdir`` and a file published by a hard link (both fail, atomically, on
a name that exists), the next free name (``-2``, ``-3``, ...) taken instead, so no file is ever
replaced, whichever process writes beside it. A file is written under a hidden temporary name
in its folder and renamed (or published) when complete (``write_file``): a process killed
while writing leaves no file under the final name, which is absent or whole.
"""

from __future__ import annotations

import errno
import os
import re
import secrets
from collections.abc import Callable
from pathlib import Path

from overplot.errors import OverplotError

NAME_RULE = (
    "letters, digits, '.', '_', '-' and '+', beginning with a letter or a digit, "
    "at most 100 characters"
)
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_+.\-]{0,99}")
MAX_TRIES = 1000  # free names tried before giving up (a folder that full is a fault itself)


class PathError(OverplotError, ValueError):
    """A name that is not a plain file-name part, or a path outside its folder."""


def plain_name(name: str) -> bool:
    """Whether ``name`` may be a part of a file name (``NAME_RULE``): never a path."""
    return bool(_NAME.fullmatch(name)) and ".." not in name


def inside(folder: str | Path, name: str) -> Path:
    """``folder / name``, refused unless ``name`` is one plain part (``NAME_RULE``, plus a
    suffix such as ``.pdf``) and the path, symbolic links resolved, is directly in ``folder``.

    Raises
    ------
    PathError
        For an absolute name, a separator, ``..``, a hidden name, or a link out of the folder.
    """
    path = _plain(folder, name)
    if path.resolve().parent != Path(folder).resolve():
        raise PathError(f"{name!r} leads out of {folder}")
    return path


def _plain(folder: str | Path, name: str) -> Path:
    """``folder / name`` for a plain file name ``name`` (``NAME_RULE``), else a ``PathError``."""
    if not plain_name(name):
        raise PathError(f"{name!r} is not a file name in {folder}: expected {NAME_RULE}")
    return Path(folder) / name


def _candidates(stem: str, suffix: str) -> list[str]:
    return [f"{stem}{suffix}"] + [f"{stem}-{n}{suffix}" for n in range(2, MAX_TRIES + 1)]


def claim_folder(parent: str | Path, name: str) -> Path:
    """A new, empty folder ``name`` in ``parent`` (created with it), or ``name-2``, ...: the
    first that did not exist. ``mkdir`` is atomic, so two sessions never share one."""
    parent = Path(parent)
    parent.mkdir(parents=True, exist_ok=True)
    for candidate in _candidates(name, ""):
        path = _plain(parent, candidate)  # mkdir never follows a link there: it is taken
        try:
            path.mkdir()
        except FileExistsError:
            continue
        return path
    raise FileExistsError(errno.EEXIST, f"no free name for {name!r} in {parent}")


def publish(partial: str | Path, wanted: str | Path) -> Path:
    """Give the complete file ``partial`` the name ``wanted``, or ``<stem>-2<suffix>``, ...:
    the first free one in its folder; returns it. A hard link fails on a name that exists,
    so a file is never replaced; the partial name is removed once the link is made."""
    partial, wanted = Path(partial), Path(wanted)
    for candidate in _candidates(wanted.stem, wanted.suffix):
        path = _plain(wanted.parent, candidate)  # nor does link: a link there is a name taken
        try:
            os.link(partial, path)
        except FileExistsError:
            continue
        partial.unlink()
        return path
    raise FileExistsError(errno.EEXIST, f"no free name for {wanted.name!r} in {wanted.parent}")


PARTIAL_SUFFIX = ".part"  # a file still being written: hidden (a leading dot) and so named


def _new_partial(path: Path) -> Path:
    """A new, empty, hidden file beside ``path``, with the permissions any new file gets
    (``mkstemp`` would make it private to its owner, and so the final file)."""
    for _ in range(MAX_TRIES):
        partial = path.with_name(f".{path.name}.{secrets.token_hex(4)}{PARTIAL_SUFFIX}")
        try:
            os.close(os.open(partial, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666))
        except FileExistsError:
            continue
        return partial
    raise FileExistsError(errno.EEXIST, f"no free partial name beside {path}")


def write_file(path: str | Path, write: Callable[[Path], object], *, replace: bool) -> Path:
    """Write a file whole or not at all: ``write`` fills a hidden temporary file beside
    ``path``, which is synced and then renamed to ``path`` (``replace``: a file the user named,
    replaced if it exists) or published under ``path``'s first free name (``publish``: a file
    of a session, never replacing one). Returns the final path.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = _new_partial(path)
    try:
        write(partial)
        with partial.open("rb") as done:  # on disk before it has its name: a crash keeps it whole
            os.fsync(done.fileno())
        if replace:
            partial.replace(path)
            return path
        return publish(partial, path)
    finally:
        partial.unlink(missing_ok=True)
