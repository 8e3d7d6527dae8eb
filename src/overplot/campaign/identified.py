"""A flight's identified derivatives per maneuver (``campaign --identify``): the maneuvers of
each axis read as ``overplot identify`` reads them (a recording's own maneuvers, or a file's
found by its pilot's controls, ``analysis.from_file``), each identified alone from its card at
the condition flown (``analysis.identify.identify_card``), as ``identify`` does.

A file's maneuvers of an axis are numbered by that axis; each is given the engine's number of
the maneuver it overlaps most. Columns: ``id_<NAME>`` the estimate, ``id_<NAME>_2sigma`` its
bound (in the derivative's own unit: 1/s, 1/s^2 per rad, as the card's).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any

from overplot.analysis.airframe import AXES, flown_condition
from overplot.analysis.from_file import file_maneuvers
from overplot.analysis.identify import CARD_AXES, identify_card
from overplot.analysis.records import Record
from overplot.campaign.plan import Flight
from overplot.errors import OverplotError
from overplot.lti.card import ModelCard
from overplot.lti.statespace import FloatArray
from overplot.telemetry.channel_map import ChannelMap
from overplot.telemetry.sources import read_table


def _columns(card: ModelCard, record: Record, flown: Mapping[str, FloatArray]) -> dict[str, Any]:
    try:
        result = identify_card(card, [record], condition=flown_condition(card, flown))
    except (OverplotError, ValueError, ArithmeticError):
        return {}
    estimates = json.loads(result.estimate.to_json())["estimates"]
    columns: dict[str, Any] = {}
    for name, value in estimates.items():
        columns[f"id_{name}"] = value["value"]
        columns[f"id_{name}_2sigma"] = value["bound_2sigma"]
    return columns


def _overlap(window: tuple[float, float], maneuver: Mapping[str, Any]) -> float:
    return float(min(window[1], maneuver["t_end"]) - max(window[0], maneuver["t_start"]))


def identified_columns(
    flight: Flight,
    cards: Mapping[str, ModelCard],
    numbers: Sequence[int],
    metrics: Mapping[str, Any],
) -> dict[int, dict[str, Any]]:
    """Per engine maneuver number (those of ``numbers``), the identified derivatives."""
    found: dict[int, dict[str, Any]] = {}
    if flight.path.is_dir():
        from overplot.analysis.from_recording import flown_samples, maneuver_axis, maneuver_record
        from overplot.record import read_recording

        rec = read_recording(flight.path)
        for number in numbers:
            axis = maneuver_axis(rec, number)
            if axis in cards:
                record = maneuver_record(rec, number, cards[axis])
                found[number] = _columns(cards[axis], record, flown_samples(rec, [number]))
        return found
    table = read_table(
        flight.path, ChannelMap.load(flight.channel_map) if flight.channel_map else None
    )
    maneuvers = [m for m in metrics["maneuvers"] if m["number"] in numbers]
    for axis, card in cards.items():
        file = file_maneuvers(table, AXES[CARD_AXES[axis]])
        for k, window in enumerate(file.windows, start=1):
            best = max(maneuvers, key=lambda m: _overlap(window, m), default=None)
            if best is None or _overlap(window, best) <= 0:
                continue
            [record] = file.records([k], name=flight.name)
            found.setdefault(best["number"], {}).update(
                _columns(card, record, file.flown_samples([k]))
            )
    return found
