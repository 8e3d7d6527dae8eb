"""What a flight file holds, before anything else is run on it (``overplot inspect``).

Its parameters (all of them, mapped or not), sample rate (the nominal period is the median
step), time span, every gap (``windows.time_gaps``) and the clock jitter (the largest
deviation of a step from the nominal one outside gaps, % of the period), what the reader
rejected, each channel's range and unit, and the maneuvers found (``windows``) with what
moved in each; for a Chapter 10 file its channels (``telemetry.inventory``); with a test
point's cards, the sign and scale check of each surface (``sign_check``), each disagreement
with the line of the map to change.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from overplot.analysis.sign_check import SurfaceCheck, card_control_derivatives, check_surfaces
from overplot.analysis.windows import ACTIVE_FRACTION, LEAD_S, maneuver_windows, time_gaps
from overplot.channels import PILOT_CONTROLS, SURFACES, validate_name
from overplot.errors import DecodeError
from overplot.lti.card import ModelCard
from overplot.telemetry.channel_map import DEFAULT_TIME, ChannelMap, MapEntry
from overplot.telemetry.intake import InputReport
from overplot.telemetry.inventory import Ch10Listing, ch10_listing, file_parameters
from overplot.telemetry.resample import Clock, nominal_period_s
from overplot.telemetry.sources import file_kind, read_table
from overplot.telemetry.tables import FrameTable

NOISE_SIGMAS = 6.0
"""An input moved in a maneuver when it left its trim by more than this many standard
deviations of its noise in the quiet before (noise alone seldom reaches 4)."""


@dataclass(frozen=True)
class Parameter:
    """A parameter of the file: ``role`` is ``time``, ``mapped`` (to ``channel``),
    ``channel`` (named as an overplot channel already) or ``unmapped``."""

    name: str
    role: str
    channel: str | None = None


@dataclass(frozen=True)
class Maneuver:
    """A maneuver found in the inputs: its span, s, and each input that left its trim, with
    its largest departure (in the channel's unit)."""

    number: int
    start_s: float
    end_s: float
    moved: dict[str, float]


@dataclass
class FileSummary:
    """Everything ``overplot inspect`` says about a file (``to_dict`` is its ``--json``)."""

    path: Path
    kind: str
    parameters: list[Parameter]
    problem: str | None = None  # why the data could not be read (no map for foreign names)
    samples: int = 0
    period_s: float = 0.0
    span_s: tuple[float, float] = (0.0, 0.0)
    gaps: list[tuple[float, float]] = field(default_factory=list)
    jitter_pct: float = 0.0
    jitter_at_s: float | None = None
    input: InputReport = field(default_factory=InputReport)
    ranges: dict[str, tuple[float, float, str]] = field(default_factory=dict)
    maneuvers: list[Maneuver] = field(default_factory=list)
    ch10: Ch10Listing | None = None
    checks: list[SurfaceCheck] = field(default_factory=list)
    fixes: dict[str, str] = field(default_factory=dict)  # surface -> the map's line to change

    @property
    def rate_hz(self) -> float:
        return 1.0 / self.period_s if self.period_s > 0 else 0.0

    def to_dict(self) -> dict[str, Any]:
        return {
            "file": str(self.path),
            "kind": self.kind,
            "parameters": [
                {"name": p.name, "role": p.role, "channel": p.channel} for p in self.parameters
            ],
            "problem": self.problem,
            "samples": self.samples,
            "period_s": self.period_s,
            "rate_hz": self.rate_hz,
            "span_s": list(self.span_s),
            "gaps": [{"from_s": a, "to_s": b, "length_s": b - a} for a, b in self.gaps],
            "jitter_pct": self.jitter_pct,
            "jitter_at_s": self.jitter_at_s,
            "input": self.input.to_dict(),
            "channels": {
                name: {"min": _finite(lo), "max": _finite(hi), "unit": unit}
                for name, (lo, hi, unit) in self.ranges.items()
            },
            "maneuvers": [
                {"number": m.number, "start_s": m.start_s, "end_s": m.end_s, "moved": m.moved}
                for m in self.maneuvers
            ],
            "chapter10": self.ch10.to_dict() if self.ch10 is not None else None,
            "checks": [{**c.to_dict(), "map_fix": self.fixes.get(c.surface)} for c in self.checks],
        }


def _finite(value: float) -> float | None:
    """A number for JSON: None for a channel with no finite sample (JSON has no NaN)."""
    return value if np.isfinite(value) else None


def _moved(
    t_s: NDArray[np.float64], inputs: Mapping[str, NDArray[np.float64]], start: float, end: float
) -> dict[str, float]:
    """Each input that left its trim (its mean over the window's first ``LEAD_S``, the quiet
    before the maneuver) by more than ``ACTIVE_FRACTION`` of its largest departure anywhere
    and more than ``NOISE_SIGMAS`` times its noise there, with its largest departure in the
    window."""
    inside = (t_s >= start) & (t_s <= end)
    quiet = inside & (t_s < start + LEAD_S)
    moved: dict[str, float] = {}
    for name, trace in inputs.items():
        trim = float(np.nanmean(trace[quiet])) if quiet.any() else float(trace[inside][0])
        departure = float(np.nanmax(np.abs(trace[inside] - trim)))
        overall = float(np.nanmax(np.abs(trace - np.nanmean(trace))))
        noise = float(np.nanstd(trace[quiet])) if quiet.sum() > 2 else 0.0
        if departure > max(ACTIVE_FRACTION * overall, NOISE_SIGMAS * noise, 0.0):
            moved[name] = departure
    return moved


def _read(path: Path, channel_map: ChannelMap | None) -> FrameTable:
    """The file's data with its clock as recorded (a Chapter 10 file's channels overplot
    cannot read are skipped by the reader; the listing names them)."""
    return read_table(path, channel_map, as_recorded=True)


def _parameters(names: list[str], channel_map: ChannelMap | None) -> list[Parameter]:
    time = (channel_map.time if channel_map else DEFAULT_TIME).parameter
    mapped = {e.parameter: e.channel for e in channel_map.entries} if channel_map else {}
    out: list[Parameter] = []
    for name in names:
        if name == time:
            out.append(Parameter(name, "time"))
        elif name in mapped:
            out.append(Parameter(name, "mapped", mapped[name]))
        elif channel_map is None and _is_channel(name):
            out.append(Parameter(name, "channel", name))
        else:
            out.append(Parameter(name, "unmapped"))
    return out


def _is_channel(name: str) -> bool:
    try:
        validate_name(name)
    except ValueError:
        return False
    return True


def map_fix(check: SurfaceCheck, entry: MapEntry, source: str) -> str | None:
    """The line of the map to change for a sign or unit disagreement (None for the others)."""
    where = f"{source} line {entry.line} (parameter {entry.parameter!r})"
    if check.kind == "sign":
        return f"{where}: scale = {-entry.scale:g} (it is {entry.scale:g})"
    if check.kind == "unit" and check.ratio is not None:
        sign = f", scale = {-entry.scale:g}" if check.ratio < 0 else ""
        if abs(check.ratio) > 1:
            return f'{where}: from_unit = "rad"{sign}'
        return f"{where}: remove from_unit = {entry.from_unit!r}{sign}"
    return None


def inspect_file(
    path: str | os.PathLike[str],
    channel_map: ChannelMap | None = None,
    cards: Mapping[str, ModelCard] | None = None,
) -> FileSummary:
    """What the file ``path`` holds; with ``cards`` (a test point's), the surfaces' check.

    Raises
    ------
    DecodeError
        For a file that cannot be read at all (unknown kind, damaged); a file whose
        parameters are not channels and that has no map is summarised, with ``problem``.
    """
    path = Path(path)
    kind = file_kind(path)
    summary = FileSummary(path, kind.name, _parameters(file_parameters(path), channel_map))
    if kind.stream is not None:
        summary.ch10 = ch10_listing(path)
    foreign = [p.name for p in summary.parameters if p.role == "unmapped"]
    timed = any(p.role == "time" for p in summary.parameters) or kind.stream is not None
    if channel_map is None and (foreign or not timed):
        no_time = "" if timed else f"no time parameter {DEFAULT_TIME.parameter!r}; "
        summary.problem = (
            f"{path}: {no_time}{len(foreign)} of its parameters are not overplot channels "
            "(the first "
            f"{foreign[0]!r}): give a channel map (--map, docs/channel-maps.md) naming them"
            if foreign
            else f"{path}: {no_time}give a channel map (--map) whose [time] names it"
        )
        return summary
    try:
        table = _read(path, channel_map)
    except DecodeError as exc:
        if exc.reason != "bad_name":
            raise
        summary.problem = str(exc)
        return summary
    t = table.t_s
    summary.input = table.input
    summary.samples = len(table)
    summary.period_s = nominal_period_s(t)
    summary.span_s = (float(t[0]), float(t[-1]))
    summary.gaps = time_gaps(t)
    clock = Clock.of(t)
    summary.jitter_pct, summary.jitter_at_s = 100.0 * clock.jitter, clock.worst_at_s
    channels = {name: table.channel(name) for name in table.schema.names}
    for name, values in channels.items():
        unit = validate_name(name)
        finite = values[np.isfinite(values)]
        lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (np.nan, np.nan)
        summary.ranges[name] = (lo, hi, unit.suffix if unit else "")
    movers = {c: channels[c] for c in PILOT_CONTROLS if c in channels} or {
        c: channels[c] for c in SURFACES if c in channels
    }
    windows = maneuver_windows(t, movers) if movers else []
    watched = {c: channels[c] for c in (*PILOT_CONTROLS, *SURFACES) if c in channels}
    summary.maneuvers = [
        Maneuver(k, a, b, _moved(t, watched, a, b)) for k, (a, b) in enumerate(windows, start=1)
    ]
    if cards is not None:
        summary.checks = check_surfaces(t, channels, card_control_derivatives(cards), windows)
        by_channel = {e.channel: e for e in channel_map.entries} if channel_map else {}
        for check in summary.checks:
            entry = by_channel.get(check.surface)
            fix = map_fix(check, entry, channel_map.source) if entry and channel_map else None
            if fix is not None:
                summary.fixes[check.surface] = fix
    return summary
