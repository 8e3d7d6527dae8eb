"""Test-point cards (TOML): what the model bank is built from.

One ``[[testpoint]]`` table per test point (DESIGN.md, "Test-point cards")::

    [[testpoint]]
    name = "TP1-M04-H00"
    aircraft = "f16"            # f16 | demo | x29like | jsbsim:NAME
    vt_fps = 502                # or mach = 0.45
    alt_ft = 0
    xcg = 0.35                  # optional
    weight_lb = 20500           # optional
    axes = ["longitudinal", "lateral"]
    drive = "surfaces"          # or "stick"
    dt_s = 0.025
    [testpoint.tolerances]      # per channel: {abs = ..., rel = ...}
    [testpoint.limits]          # per surface: {rate_dps = ..., min = ..., max = ...}
    [testpoint.model_errors]    # derivative name = scale factor

A card that is wrong is refused with one line naming the file, the test point and the field.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from overplot.aircraft.derivatives import resolve
from overplot.aircraft.model import FlightCondition
from overplot.aircraft.registry import AIRCRAFT_NAMES
from overplot.channels import validate_name
from overplot.errors import AircraftError, CardError, ChannelNameError, ModelError
from overplot.lti.card import AXES, DRIVES, SurfaceLimits, Tolerance
from overplot.paths import NAME_RULE, plain_name

_KNOWN_FIELDS = {
    "name", "aircraft", "vt_fps", "mach", "alt_ft", "xcg", "weight_lb", "axes", "drive", "dt_s",
    "turn_rate_radps", "pull_up_radps", "outputs", "tolerances", "limits", "model_errors",
}  # fmt: skip


@dataclass(frozen=True)
class TestPoint:
    """One test point of a card: where to trim, which models to build, how to judge them."""

    __test__ = False  # not a pytest test class, whatever its name

    name: str
    aircraft: str
    condition: FlightCondition
    axes: tuple[str, ...] = AXES
    drive: str = "surfaces"
    dt_s: float = 0.025
    outputs: tuple[str, ...] | None = None
    tolerances: dict[str, Tolerance] = field(default_factory=dict)
    limits: dict[str, SurfaceLimits] = field(default_factory=dict)
    model_errors: dict[str, float] = field(default_factory=dict)


class _Fields:
    """Reads one test point's table, naming the test point and field in every error."""

    def __init__(self, table: Mapping[str, Any], where: str) -> None:
        self.table = table
        self.where = where

    def error(self, key: str, expected: str, got: Any) -> CardError:
        return CardError(f"{self.where} field {key!r}: expected {expected}, got {got!r}")

    def number(
        self, key: str, *, default: float | None = None, positive: bool = False
    ) -> float | None:
        if key not in self.table:
            return default
        value = self.table[key]
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
        ):
            raise self.error(key, "a finite number", value)
        if positive and value <= 0:
            raise self.error(key, "a positive number", value)
        return float(value)

    def text(
        self, key: str, *, choices: tuple[str, ...] | None = None, default: str | None = None
    ) -> str:
        value = self.table.get(key, default)
        if not isinstance(value, str) or not value:
            raise self.error(key, "a string", value)
        if choices and value not in choices:
            raise self.error(key, f"one of {list(choices)}", value)
        return value

    def names(self, key: str, *, choices: tuple[str, ...] | None = None) -> tuple[str, ...] | None:
        if key not in self.table:
            return None
        value = self.table[key]
        if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
            raise self.error(key, "a non-empty list of names", value)
        for item in value:
            if choices and item not in choices:
                raise self.error(key, f"names from {list(choices)}", item)
        return tuple(value)

    def subtable(self, key: str) -> dict[str, Any]:
        value = self.table.get(key, {})
        if not isinstance(value, dict):
            raise self.error(key, "a table", value)
        return value

    def channel(self, key: str, name: str) -> None:
        try:
            validate_name(name)
        except ChannelNameError as exc:
            raise CardError(f"{self.where} field '{key}.{name}': {exc}") from None


def _parse_testpoint(table: Mapping[str, Any], source: str, number: int) -> TestPoint:
    where = f"{source} testpoint #{number}"
    fields = _Fields(table, where)
    unknown = sorted(set(table) - _KNOWN_FIELDS)
    if unknown:
        raise CardError(
            f"{where} unknown field {unknown[0]!r} (known: {', '.join(sorted(_KNOWN_FIELDS))})"
        )
    name = fields.text("name")
    if not plain_name(name):  # it names files: model cards, recordings, hard copies
        raise fields.error("name", f"a test-point name of {NAME_RULE}", name)
    fields.where = where = f"{source} testpoint {name!r}"
    aircraft = fields.text("aircraft")
    if (":" in aircraft and not aircraft.startswith("jsbsim:")) or (
        ":" not in aircraft and aircraft not in AIRCRAFT_NAMES
    ):
        *first, last = (repr(n) for n in AIRCRAFT_NAMES)
        raise fields.error("aircraft", f"{', '.join(first)} or {last}", aircraft)
    vt_fps = fields.number("vt_fps", positive=True)
    mach = fields.number("mach", positive=True)
    if (vt_fps is None) == (mach is None):
        raise CardError(f"{where}: give exactly one of 'vt_fps' and 'mach'")
    alt_ft = fields.number("alt_ft")
    if alt_ft is None:
        raise CardError(f"{where} field 'alt_ft': missing")
    try:
        condition = FlightCondition(
            alt_ft=alt_ft,
            vt_fps=vt_fps,
            mach=mach,
            xcg=fields.number("xcg"),
            weight_lb=fields.number("weight_lb", positive=True),
            turn_rate_radps=fields.number("turn_rate_radps", default=0.0) or 0.0,
            pull_up_radps=fields.number("pull_up_radps", default=0.0) or 0.0,
        )
    except AircraftError as exc:  # the condition's own check (aircraft.model)
        raise CardError(f"{where}: {exc}") from None
    tolerances = {}
    for channel, raw in fields.subtable("tolerances").items():
        fields.channel("tolerances", channel)
        sub = _Fields(raw if isinstance(raw, dict) else {}, f"{where} tolerances.{channel}")
        if not isinstance(raw, dict) or set(raw) - {"abs", "rel"}:
            raise fields.error(f"tolerances.{channel}", "a table {abs = ..., rel = ...}", raw)
        tolerances[channel] = Tolerance(
            abs=sub.number("abs", default=0.0) or 0.0, rel=sub.number("rel", default=0.0) or 0.0
        )
    limits = {}
    for surface, raw in fields.subtable("limits").items():
        fields.channel("limits", surface)
        if (
            not isinstance(raw, dict)
            or set(raw) - {"min", "max", "rate_dps"}
            or not {"min", "max"} <= set(raw)
        ):
            raise fields.error(
                f"limits.{surface}", "a table {min = ..., max = ..., rate_dps = ...}", raw
            )
        sub = _Fields(raw, f"{where} limits.{surface}")
        lower, upper = sub.number("min"), sub.number("max")
        assert lower is not None and upper is not None
        if not lower < upper:
            raise fields.error(f"limits.{surface}", "min < max", raw)
        limits[surface] = SurfaceLimits(
            min=lower, max=upper, rate_dps=sub.number("rate_dps", positive=True)
        )
    model_errors = {}
    for derivative, scale in fields.subtable("model_errors").items():
        if (
            isinstance(scale, bool)
            or not isinstance(scale, int | float)
            or not math.isfinite(scale)
        ):
            raise fields.error(f"model_errors.{derivative}", "a finite scale factor", scale)
        try:
            resolve(derivative)
        except ModelError as exc:
            raise CardError(f"{where} field 'model_errors.{derivative}': {exc}") from None
        model_errors[derivative] = float(scale)
    outputs = fields.names("outputs")
    for channel in outputs or ():
        fields.channel("outputs", channel)
    return TestPoint(
        name=name,
        aircraft=aircraft,
        condition=condition,
        axes=fields.names("axes", choices=AXES) or AXES,
        drive=fields.text("drive", choices=DRIVES, default="surfaces"),
        dt_s=fields.number("dt_s", default=0.025, positive=True) or 0.025,
        outputs=outputs,
        tolerances=tolerances,
        limits=limits,
        model_errors=model_errors,
    )


def parse_cards(text: str, *, source: str = "cards") -> list[TestPoint]:
    """Parse a TOML test-point card. Raises ``CardError`` naming the test point and field."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CardError(f"{source}: not valid TOML: {exc}") from None
    tables = data.get("testpoint")
    if not isinstance(tables, list) or not tables:
        raise CardError(f"{source}: expected one or more [[testpoint]] tables, found none")
    points = [_parse_testpoint(t, source, i + 1) for i, t in enumerate(tables)]
    names = [p.name for p in points]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise CardError(f"{source}: test point names must be unique, {twice[0]!r} appears twice")
    return points


def load_cards(path: str | Path) -> list[TestPoint]:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise CardError(f"{path}: not UTF-8 text (byte {exc.start}); a card file is TOML") from None
    return parse_cards(text, source=str(path))
