"""The campaign file (CAMPAIGN.toml, docs/campaign.md): the flights, the test point of each
maneuver, the planned next test points, and the modes' limits (the damping minimums, the
roll mode's maximum time constant, the Dutch roll's frequency floor, the short period's
damping maximum).

Paths are relative to the campaign file's folder. This is the one reader of the format; a
wrong field is refused with one line naming the file and the field, as the cards are.
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from overplot.errors import CardError

ABSCISSAE = ("mach", "qbar_psf", "alt_ft")
"""What the trend may be plotted against: the maneuver's measured flight condition."""

MODES = ("short_period", "dutch_roll", "roll")
"""The modes a campaign follows: short period, Dutch roll, roll subsidence."""

DEFAULT_MINIMUM_DAMPING = {"short_period": 0.35, "dutch_roll": 0.19}
"""MIL-STD-1797A-style level 1 minimum damping ratios, class IV, Category A (docs/campaign.md)."""
DEFAULT_ROLL_TAU_MAX_S = 1.0
"""MIL-STD-1797A-style level 1 maximum roll-mode time constant, class IV, Category A, s."""
DEFAULT_DUTCH_ROLL_ZETA_WN_RADPS = 0.35
"""MIL-STD-1797A-style level 1 minimum Dutch roll zeta times wn, class IV, Category A, rad/s."""
DEFAULT_DUTCH_ROLL_WN_MIN_RADPS = 1.0
"""MIL-STD-1797A-style level 1 minimum Dutch roll natural frequency, class IV, Category A."""
DEFAULT_SHORT_PERIOD_MAX = 1.30
"""MIL-STD-1797A-style level 1 maximum short-period damping ratio, class IV, Category A."""

_CAMPAIGN_FIELDS = {"name", "cards", "models", "trend_against", "minimum_damping"}
_FLIGHT_FIELDS = {"name", "recording", "file", "map", "testpoint", "maneuver"}
_LIMIT_FIELDS = {
    *DEFAULT_MINIMUM_DAMPING,
    "roll_tau_max_s",
    "dutch_roll_zeta_wn_radps",
    "dutch_roll_wn_min_radps",
    "short_period_max",
}


@dataclass(frozen=True)
class Flight:
    """One flight: its data (a recording folder or a flight file with its map), the test point
    its maneuvers belong to, and the maneuvers (by number) flown at another one."""

    name: str
    path: Path
    testpoint: str
    channel_map: Path | None = None
    maneuver_testpoints: dict[int, str] = field(default_factory=dict)

    def testpoint_of(self, maneuver: int) -> str:
        return self.maneuver_testpoints.get(maneuver, self.testpoint)


@dataclass(frozen=True)
class Campaign:
    """A campaign file, read: paths resolved against its folder."""

    name: str
    source: Path
    cards: Path | None
    models: Path | None
    trend_against: str
    minimum_damping: dict[str, float]
    roll_tau_max_s: float
    dutch_roll_zeta_wn_radps: float
    dutch_roll_wn_min_radps: float
    short_period_max: float
    flights: tuple[Flight, ...]
    next_points: tuple[str, ...]


def _where(source: Path, table: str, key: str) -> str:
    return f"{source}: field {table}.{key}" if table else f"{source}: field {key}"


def _str(data: Mapping[str, Any], key: str, source: Path, table: str) -> str:
    value = data.get(key)
    if not isinstance(value, str) or not value:
        raise CardError(f"{_where(source, table, key)}: expected a string, got {value!r}")
    return value


def _unknown(data: Mapping[str, Any], known: set[str], source: Path, table: str) -> None:
    extra = sorted(set(data) - known)
    if extra:
        raise CardError(
            f"{_where(source, table, extra[0])}: unknown (expected one of {sorted(known)})"
        )


def _table(data: Mapping[str, Any], key: str, source: Path, table: str) -> dict[str, Any]:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise CardError(f"{_where(source, table, key)}: expected a table, got {value!r}")
    return value


def _list(data: Mapping[str, Any], key: str, source: Path) -> list[dict[str, Any]]:
    value = data.get(key, [])
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        raise CardError(f"{_where(source, '', key)}: expected [[{key}]] tables")
    return value


def _positive(data: Mapping[str, Any], key: str, source: Path, table: str) -> float:
    value = data[key]
    if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
        raise CardError(f"{_where(source, table, key)}: expected a positive number, got {value!r}")
    return float(value)


def _flight(data: dict[str, Any], index: int, folder: Path, source: Path) -> Flight:
    table = f"flight[{index}]"
    _unknown(data, _FLIGHT_FIELDS, source, table)
    name = _str(data, "name", source, table)
    if ("recording" in data) == ("file" in data):
        raise CardError(f"{source}: {table} ({name}): give exactly one of 'recording' and 'file'")
    kind = "recording" if "recording" in data else "file"
    path = folder / _str(data, kind, source, table)
    if not path.exists():
        raise CardError(f"{_where(source, table, kind)}: no such {kind} {path}")
    if kind == "recording" and "map" in data:
        raise CardError(f"{_where(source, table, 'map')}: a recording has standard channels")
    channel_map = folder / _str(data, "map", source, table) if "map" in data else None
    maneuvers: dict[int, str] = {}
    for k, entry in enumerate(_list(data, "maneuver", source)):
        where = f"{table}.maneuver[{k}]"
        _unknown(entry, {"number", "testpoint"}, source, where)
        number = entry.get("number")
        if isinstance(number, bool) or not isinstance(number, int) or number < 1:
            raise CardError(f"{_where(source, where, 'number')}: expected a maneuver number")
        maneuvers[number] = _str(entry, "testpoint", source, where)
    return Flight(name, path, _str(data, "testpoint", source, table), channel_map, maneuvers)


def parse_campaign(text: str, *, source: Path) -> Campaign:
    """The campaign file ``text``, read from ``source`` (its folder: where paths start)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CardError(f"{source}: not valid TOML: {exc}") from None
    _unknown(data, {"campaign", "flight", "next"}, source, "")
    head = _table(data, "campaign", source, "")
    _unknown(head, _CAMPAIGN_FIELDS, source, "campaign")
    folder = source.resolve().parent  # absolute: a Dask worker may run elsewhere
    if ("cards" in head) == ("models" in head):
        raise CardError(f"{source}: field campaign.cards: give exactly one of 'cards' and 'models'")
    bank = {k: folder / _str(head, k, source, "campaign") for k in ("cards", "models") if k in head}
    for key, path in bank.items():
        if not path.exists():
            raise CardError(f"{_where(source, 'campaign', key)}: no such path {path}")
    against = head.get("trend_against", "mach")
    if against not in ABSCISSAE:
        raise CardError(
            f"{_where(source, 'campaign', 'trend_against')}: expected one of "
            f"{list(ABSCISSAE)}, got {against!r}"
        )
    limits = _table(head, "minimum_damping", source, "campaign")
    _unknown(limits, _LIMIT_FIELDS, source, "campaign.minimum_damping")
    checked = {k: _positive(limits, k, source, "campaign.minimum_damping") for k in limits}
    minimum_damping = {
        **DEFAULT_MINIMUM_DAMPING,
        **{k: v for k, v in checked.items() if k in DEFAULT_MINIMUM_DAMPING},
    }
    short_period_max = checked.get("short_period_max", DEFAULT_SHORT_PERIOD_MAX)
    if short_period_max <= minimum_damping["short_period"]:
        raise CardError(
            f"{_where(source, 'campaign.minimum_damping', 'short_period_max')}: "
            f"{short_period_max:g} is not above the minimum {minimum_damping['short_period']:g}"
        )
    flights = tuple(
        _flight(f, i, folder, source) for i, f in enumerate(_list(data, "flight", source))
    )
    if not flights:
        raise CardError(f"{_where(source, '', 'flight')}: the campaign has no [[flight]]")
    names = [f.name for f in flights]
    if len(set(names)) != len(names):
        twice = next(n for n in names if names.count(n) > 1)
        raise CardError(f"{_where(source, 'flight', 'name')}: {twice!r} is given twice")
    nexts = _list(data, "next", source)
    for k, entry in enumerate(nexts):
        _unknown(entry, {"testpoint"}, source, f"next[{k}]")
    return Campaign(
        name=_str(head, "name", source, "campaign"),
        source=source,
        cards=bank.get("cards"),
        models=bank.get("models"),
        trend_against=against,
        minimum_damping=minimum_damping,
        roll_tau_max_s=checked.get("roll_tau_max_s", DEFAULT_ROLL_TAU_MAX_S),
        dutch_roll_zeta_wn_radps=checked.get(
            "dutch_roll_zeta_wn_radps", DEFAULT_DUTCH_ROLL_ZETA_WN_RADPS
        ),
        dutch_roll_wn_min_radps=checked.get(
            "dutch_roll_wn_min_radps", DEFAULT_DUTCH_ROLL_WN_MIN_RADPS
        ),
        short_period_max=short_period_max,
        flights=flights,
        next_points=tuple(
            _str(entry, "testpoint", source, f"next[{k}]") for k, entry in enumerate(nexts)
        ),
    )


def load_campaign(path: str | Path) -> Campaign:
    """Read the campaign file at ``path``."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CardError(f"{path}: no such campaign file") from None
    except UnicodeDecodeError as exc:
        raise CardError(f"{path}: not UTF-8 text (byte {exc.start}); a campaign is TOML") from None
    return parse_campaign(text, source=path)
