"""The live session's options, as ``create_app``, ``serve`` and the bus's engine pass them on
to ``live.LiveSession`` (which says what each means and its default); and ``LiveRun``, all
that ``overplot serve`` and ``overplot engine`` take from their shared flags
(``cli/live.live_setup``), given whole to ``run.serve`` or ``bus_engine.run_engine``."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TypedDict

from overplot.bank.bank import ModelBank
from overplot.compare.replay import ManeuverResult
from overplot.compare.session import ComparisonSession
from overplot.lti.card import ModelCard
from overplot.telemetry.sources import TelemetryIn

SessionFactory = Callable[[Mapping[str, ModelCard]], ComparisonSession]


class LiveOptions(TypedDict, total=False):
    testpoint: str | None
    auto_initialize: bool
    record_dir: Path | None
    make_session: SessionFactory
    on_maneuver: Callable[[ManeuverResult], None] | None


class LiveRun(TypedDict):
    """A live session from the command line: its bank, telemetry, tokens (None: from the
    environment, else generated), hard copies (``hard_copies`` False: ``--no-reports``), the
    session's options, and where its lines go."""

    bank: ModelBank
    telemetry: TelemetryIn
    operator_token: str | None
    engineer_token: str | None
    report_dir: Path
    hard_copies: bool
    testpoint: str | None
    record_dir: Path | None
    make_session: SessionFactory
    announce: Callable[[str], None]
