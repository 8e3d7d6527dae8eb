"""A flight (a file, or frames from elsewhere: the bus) through the engine, as ``overplot
replay`` runs it: the one path that ``replay``, ``report FILE``, ``replay --bus`` and
``campaign`` share (the live path, the reference)."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from overplot.channels import Schema
from overplot.compare.maneuver import MAX_MANEUVER_S
from overplot.compare.replay import EngineRun, ManeuverResult, replay
from overplot.errors import OverplotError
from overplot.lti.card import ModelCard
from overplot.record import MetaEntry, Recorder
from overplot.telemetry.channel_map import ChannelMap
from overplot.telemetry.sources import FlightFrames, open_frames


def run_flight_file(
    file: Path, cards: Mapping[str, ModelCard], *, channel_map: Path | None, **run: Any
) -> tuple[EngineRun, dict[str, Any]]:
    """``run_frames`` of a flight file (``channel_map``: its parameters named)."""
    frames = open_frames(file, ChannelMap.load(channel_map) if channel_map else None)
    return run_frames(frames, str(file), cards, **run)


def run_frames(
    frames: FlightFrames,
    source: str,
    cards: Mapping[str, ModelCard],
    *,
    init_at_s: float | None = None,
    speed: float = 0.0,
    record: Path | None = None,
    max_maneuver_s: float = MAX_MANEUVER_S,
    on_maneuver: Callable[[ManeuverResult], None] | None = None,
    nonlinear: bool = True,
) -> tuple[EngineRun, dict[str, Any]]:
    """The engine's run over a flight's frames (from ``source``, a file or the bus), and the
    metrics document with the reader's ``input`` (what it rejected); ``record``, the folder
    to record the session to (made once the frames are found usable)."""
    frames.check()  # a flight mostly unusable is refused before a recording or metrics exist
    check_channels(source, frames.schema(), cards)
    testpoint = next(iter(cards.values())).testpoint
    meta = MetaEntry(source=source, testpoint=testpoint)
    recorder = Recorder(record, meta=meta) if record else None
    run = replay(
        frames,
        cards,
        init_at_s=init_at_s,
        speed=speed,
        recorder=recorder,
        max_maneuver_s=max_maneuver_s,
        on_maneuver=on_maneuver,
        nonlinear=nonlinear,
    )
    return run, {**run.metrics, "input": frames.input.to_dict()}


def check_channels(source: str, schema: Schema | None, cards: Mapping[str, ModelCard]) -> None:
    """Refuse, before anything is written, a file without a channel the models take or
    predict (estimated surface rates aside): it could only give empty figures."""
    wanted = dict.fromkeys(
        c
        for card in cards.values()
        for c in (*card.model.inputs, *card.model.outputs)
        if not c.endswith("_rate_dps")
    )
    names = schema.names if schema is not None else ()
    missing = [c for c in wanted if c not in names]
    if missing:
        raise OverplotError(
            f"{source}: no channel {', '.join(missing)}, which the test point's models take or "
            f"predict (the file has {', '.join(names) or 'none'}; --map can name them)"
        )
