"""The command tests' one ``overplot demo --headless`` run (the fixture: tests/cli/conftest.py)
and the environment of a user of their own that the commands run in."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class DemoRun:
    """The run's output folder, the HOME it ran with (its cache under ``home / "cache"``),
    and its recording's folder."""

    out: Path
    home: Path
    recording: Path


def command_env(home: Path) -> dict[str, str]:
    """A user's environment of their own: nothing of the caller's but where the code under
    test is (a worktree's src on PYTHONPATH)."""
    return {
        "PATH": "/usr/bin:/bin",
        "HOME": str(home),
        "XDG_CACHE_HOME": str(home / "cache"),
        **{k: v for k, v in os.environ.items() if k == "PYTHONPATH"},
    }
