"""The live session's options, as ``create_app``, ``serve`` and the bus's engine pass them on
to ``live.LiveSession`` (which says what each means and its default)."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TypedDict

from overplot.compare.replay import ManeuverResult
from overplot.compare.session import ComparisonSession
from overplot.lti.card import ModelCard

SessionFactory = Callable[[Mapping[str, ModelCard]], ComparisonSession]


class LiveOptions(TypedDict, total=False):
    testpoint: str | None
    auto_initialize: bool
    record_dir: Path | None
    make_session: SessionFactory
    on_maneuver: Callable[[ManeuverResult], None] | None
