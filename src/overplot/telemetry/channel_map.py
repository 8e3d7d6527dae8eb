"""Channel maps (TOML): telemetry parameter names to overplot channels, with scale, offset
and unit conversion (the format: docs/channel-maps.md).

A ground station names its parameters its own way (``AOA1``, ``82AJ01``, ``QBAR``); overplot
works in standard channels that carry their unit (``alpha_deg``, ``qbar_psf``). A map says,
per parameter, which channel it is and how its value becomes the channel's::

    channel value = convert(raw * scale + offset, from_unit -> the channel's unit)

A map also names the source's time parameter and its unit (``[time]``; default a parameter
``t`` in seconds), for the files that carry time as a column (CSV, Parquet, MATLAB).

An unknown unit or channel is an error that names itself and its line in the file (tomllib
gives no line numbers, so the line is found by searching the text for the key).
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from overplot.channels import STANDARD_CHANNELS, Schema, validate_name
from overplot.errors import ChannelMapError, ChannelNameError, DecodeError
from overplot.units import UNITS, convert

_FIELDS = {"channel", "from_unit", "scale", "offset", "custom"}
_TIME_FIELDS = {"parameter", "unit"}
_TIME_UNITS = tuple(sorted(u for u, unit in UNITS.items() if unit.quantity == "time"))


@dataclass(frozen=True)
class TimeParameter:
    """The source's time parameter (a column, a MATLAB vector) and the unit it is in."""

    parameter: str = "t"
    unit: str = "s"

    @property
    def units_per_s(self) -> float:
        return convert(1.0, "s", self.unit)

    def to_s(self, raw: NDArray[np.float64]) -> NDArray[np.float64]:
        """The time in seconds (in seconds already: the values keep their exact bits).

        Divided by the units in a second (1000 for ms, exact), not multiplied by 0.001
        (inexact): whole milliseconds become the seconds nearest them, as ``k / 40`` does.
        """
        return raw if self.unit == "s" else raw / self.units_per_s


DEFAULT_TIME = TimeParameter()
"""Without a map, or with a map that has no ``[time]``: a parameter ``t`` in seconds."""


@dataclass(frozen=True)
class Binding:
    """How the columns of a source (its parameters, in its order) become a schema's channels.

    ``channel[j] = source[columns[j]] * gain[j] + bias[j]``; ``gain`` and ``bias`` are None
    when every channel is its parameter unchanged (so values keep their exact bits).
    """

    schema: Schema
    columns: NDArray[np.intp]
    gain: NDArray[np.float64] | None
    bias: NDArray[np.float64] | None

    def apply(self, raw: NDArray[np.float64]) -> NDArray[np.float64]:
        """Rows of source values (one column per source parameter) to rows of channels."""
        out = raw[:, self.columns]
        if self.gain is not None and self.bias is not None:
            out = out * self.gain + self.bias
        return out


def direct_binding(names: Sequence[str], *, what: str) -> Binding:
    """The binding of a source whose parameters are channel names already.

    Raises
    ------
    DecodeError
        (reason ``bad_name``) naming the first parameter that is not a channel name and
        ``what`` it came from, suggesting a channel map.
    """
    try:
        schema = Schema.of(names)
    except ChannelNameError as exc:
        raise DecodeError(
            f"{what}: {exc}; give a channel map (docs/channel-maps.md) to name its channels",
            reason="bad_name",
        ) from None
    return Binding(schema, np.arange(len(names), dtype=np.intp), None, None)


@dataclass(frozen=True)
class MapEntry:
    """One parameter's mapping; ``gain`` and ``bias`` fold scale, offset and unit together."""

    parameter: str
    channel: str
    scale: float
    offset: float
    from_unit: str | None
    gain: float
    bias: float
    line: int


def _find_line(
    lines: list[str], header: re.Pattern[str], inline: re.Pattern[str], field: str | None
) -> int:
    """The 1-based line of ``field`` in the table whose header (or inline key) matches."""
    field_re = re.compile(rf"(?:^|[{{,\s]){re.escape(field)}\s*=") if field else None
    for i, text in enumerate(lines):
        if header.match(text):
            for j in range(i + 1, len(lines)):
                if lines[j].lstrip().startswith("["):
                    break
                if field_re and field_re.search(lines[j]):
                    return j + 1
            return i + 1
        if inline.match(text):
            return i + 1
    return 1


def _line_of(lines: list[str], parameter: str, field: str | None) -> int:
    """The 1-based line of ``field`` in the entry of ``parameter`` (or of the entry)."""
    key = rf'(?:"{re.escape(parameter)}"|\'{re.escape(parameter)}\'|{re.escape(parameter)})'
    header = re.compile(rf"^\s*\[\s*parameters\s*\.\s*{key}\s*\]")
    return _find_line(lines, header, re.compile(rf"^\s*{key}\s*="), field)


def _time_line(lines: list[str], field: str | None) -> int:
    """The 1-based line of ``field`` in the ``[time]`` table (or of the table)."""
    return _find_line(lines, re.compile(r"^\s*\[\s*time\s*\]"), re.compile(r"^\s*time\s*="), field)


class ChannelMap:
    """A validated channel map: entries in file order, one per parameter and per channel,
    and the source's time parameter."""

    def __init__(
        self,
        entries: Sequence[MapEntry],
        *,
        source: str = "<string>",
        time: TimeParameter = DEFAULT_TIME,
    ) -> None:
        self.entries = tuple(entries)
        self.source = source
        self.time = time
        self.schema = Schema.of(e.channel for e in self.entries)
        self._by_parameter = {e.parameter: e for e in self.entries}

    @classmethod
    def load(cls, path: str | Path) -> ChannelMap:
        """Read and validate the map in the TOML file ``path``."""
        try:
            text = Path(path).read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise ChannelMapError(f"{path}: cannot read the channel map: {exc}") from None
        return cls.from_toml(text, source=str(path))

    @classmethod
    def from_toml(cls, text: str, *, source: str = "<string>") -> ChannelMap:
        """Parse and validate a channel map; ``source`` names it in messages.

        Raises
        ------
        ChannelMapError
            Naming the source, the line, the parameter and the field at fault.
        """
        try:
            doc = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ChannelMapError(f"{source}: not valid TOML: {exc}") from None
        lines = text.splitlines()
        extra = sorted(set(doc) - {"parameters", "time"})
        if extra:
            raise ChannelMapError(
                f"{source}: unknown top-level key {extra[0]!r} "
                "(a map has [parameters.NAME] tables and a [time] table)"
            )
        time = _time(doc.get("time", {}), lines, source)
        table = doc.get("parameters")
        if not isinstance(table, dict) or not table:
            raise ChannelMapError(f"{source}: no [parameters.NAME] tables")
        entries: list[MapEntry] = []
        seen: dict[str, MapEntry] = {}
        for parameter, spec in table.items():
            entry = _entry(parameter, spec, lines, source)
            if parameter == time.parameter:
                raise ChannelMapError(
                    f"{source}:{entry.line}: parameter {parameter!r} is the time parameter "
                    f"([time] line {_time_line(lines, 'parameter')}); it cannot map to a channel"
                )
            if entry.channel in seen:
                first = seen[entry.channel]
                raise ChannelMapError(
                    f"{source}:{entry.line}: parameter {parameter!r} maps to channel "
                    f"{entry.channel!r}, as parameter {first.parameter!r} does (line {first.line})"
                )
            seen[entry.channel] = entry
            entries.append(entry)
        return cls(entries, source=source, time=time)

    def bind(self, parameters: Sequence[str], *, what: str) -> Binding:
        """The binding of a source with columns ``parameters`` (``what`` names it).

        Parameters of the source that the map does not name are left out; a parameter the
        map names and the source lacks is an error (``DecodeError``, reason ``bad_name``).
        """
        index = {p: i for i, p in enumerate(parameters)}
        missing = [e.parameter for e in self.entries if e.parameter not in index]
        if missing:
            raise DecodeError(
                f"{what} has no parameter {missing[0]!r} that the channel map {self.source} "
                f"maps to {self._by_parameter[missing[0]].channel!r}",
                reason="bad_name",
            )
        columns = np.array([index[e.parameter] for e in self.entries], dtype=np.intp)
        gain = np.array([e.gain for e in self.entries])
        bias = np.array([e.bias for e in self.entries])
        if np.all(gain == 1.0) and np.all(bias == 0.0):
            return Binding(self.schema, columns, None, None)
        return Binding(self.schema, columns, gain, bias)


def _number(value: object, where: str, field: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ChannelMapError(f"{where}: {field} is {value!r}, expected a finite number")
    return float(value)


def _table(
    spec: object, fields: set[str], where: Callable[[str | None], str], *, expected: str
) -> dict[str, object]:
    """``spec`` as a TOML table of known ``fields``; ``where(field)`` names the place."""
    if not isinstance(spec, dict):
        raise ChannelMapError(f"{where(None)}: expected {expected}")
    unknown = sorted(set(spec) - fields)
    if unknown:
        raise ChannelMapError(
            f"{where(unknown[0])}: unknown field {unknown[0]!r} "
            f"(fields: {', '.join(sorted(fields))})"
        )
    return spec


def _time(spec: object, lines: list[str], source: str) -> TimeParameter:
    def where(field: str | None) -> str:
        return f"{source}:{_time_line(lines, field)}: [time]"

    spec = _table(spec, _TIME_FIELDS, where, expected='a table with parameter = "..."')
    parameter = spec.get("parameter", DEFAULT_TIME.parameter)
    if not isinstance(parameter, str) or not parameter:
        raise ChannelMapError(
            f"{where('parameter')}: parameter is {parameter!r}, expected the name of the "
            "source's time parameter"
        )
    unit = spec.get("unit", DEFAULT_TIME.unit)
    if unit not in _TIME_UNITS:
        raise ChannelMapError(
            f"{where('unit')}: unit is {unit!r}, expected a unit of time ({', '.join(_TIME_UNITS)})"
        )
    return TimeParameter(parameter, unit)


def _entry(parameter: str, spec: object, lines: list[str], source: str) -> MapEntry:
    def where(field: str | None) -> str:
        return f"{source}:{_line_of(lines, parameter, field)}: parameter {parameter!r}"

    spec = _table(spec, _FIELDS, where, expected="a table with channel = ...")
    channel = spec.get("channel")
    if not isinstance(channel, str):
        raise ChannelMapError(
            f"{where('channel')}: channel is {channel!r}, expected a channel name"
        )
    custom = spec.get("custom", False)
    if not isinstance(custom, bool):
        raise ChannelMapError(f"{where('custom')}: custom is {custom!r}, expected true or false")
    try:
        unit = validate_name(channel)
    except ChannelNameError as exc:
        raise ChannelMapError(f"{where('channel')}: {exc}") from None
    if not custom and channel not in STANDARD_CHANNELS:
        raise ChannelMapError(
            f"{where('channel')}: {channel!r} is not a standard channel "
            f"({', '.join(STANDARD_CHANNELS)}); set custom = true for a channel of your own"
        )
    scale = _number(spec.get("scale", 1.0), where("scale"), "scale")
    offset = _number(spec.get("offset", 0.0), where("offset"), "offset")
    from_unit = spec.get("from_unit")
    factor = 1.0
    if from_unit is not None:
        if not isinstance(from_unit, str) or from_unit not in UNITS:
            raise ChannelMapError(
                f"{where('from_unit')}: unknown unit {from_unit!r} "
                f"(known: {', '.join(sorted(UNITS))})"
            )
        if unit is None:
            raise ChannelMapError(
                f"{where('from_unit')}: channel {channel!r} is dimensionless; "
                f"from_unit {from_unit!r} cannot convert to it"
            )
        try:
            factor = convert(1.0, from_unit, unit.suffix)
        except ValueError as exc:
            raise ChannelMapError(f"{where('from_unit')}: {exc}") from None
    return MapEntry(
        parameter,
        channel,
        scale,
        offset,
        from_unit,
        scale * factor,
        offset * factor,
        _line_of(lines, parameter, None),
    )
