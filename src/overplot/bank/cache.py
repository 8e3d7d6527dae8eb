"""The demo's model bank (or another card file the package ships), built on first use and
cached.

The cache is ``$XDG_CACHE_HOME/overplot`` (``~/.cache/overplot``) unless given; the folder's
name carries a hash of the demo cards and overplot's version, so an edited card or a new
release builds afresh. The build goes to a temporary folder first and is renamed into place,
so an interrupted build never leaves half a bank, and two processes building at once both end
with a whole one.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
import tempfile
from importlib import resources
from pathlib import Path

from overplot import __version__
from overplot.bank.build import build_bank
from overplot.bank.testpoints import parse_cards

DEMO_CARDS = "cards/demo.toml"
DEMO_TESTPOINT = "DEMO-TP1-600FPS-H10K"


def cache_root() -> Path:
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "overplot"


def demo_bank(cache_dir: Path | None = None, *, cards: str = DEMO_CARDS) -> Path:
    """The folder of the model bank of ``cards`` (a card file of the package; the demo's by
    default), named after the file (``demo-bank-<hash>``); built when missing (a few tenths
    of a second)."""
    text = resources.files("overplot").joinpath(cards).read_text(encoding="utf-8")
    return cached_bank(text, source=cards, prefix=f"{Path(cards).stem}-bank", cache_dir=cache_dir)


def cached_bank(
    text: str, *, source: str, prefix: str = "bank", cache_dir: Path | None = None
) -> Path:
    """The folder of the model bank of the card file ``text`` (read from ``source``), built
    when missing: a card edited (or a new release) builds afresh under a new hash."""
    digest = hashlib.sha256(f"{__version__}\n{text}".encode()).hexdigest()[:12]
    root = cache_dir or cache_root()
    folder = root / f"{prefix}-{digest}"
    if not (folder / "index.json").is_file():
        root.mkdir(parents=True, exist_ok=True)
        building = Path(tempfile.mkdtemp(prefix=f"{prefix}-", dir=root))
        try:
            build_bank(parse_cards(text, source=source), building)
            with contextlib.suppress(OSError):  # another process got there first: use its
                building.rename(folder)
        finally:
            shutil.rmtree(building, ignore_errors=True)
    return folder
