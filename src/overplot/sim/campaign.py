"""A campaign to look at (``overplot sim --campaign``): the demo aircraft flown at test points
across its envelope, with the simulator's transonic truth (``aircraft.transonic``), so that
flight departs from the model bank's prediction as Mach grows.

Writes into one folder: ``cards.toml`` (the test points flown and the planned next ones, in
DESIGN.md's card format), ``flights/NAME.parquet`` (one flight file per test point, standard
channels, the truth beside it as ``NAME.truth.json``) and ``campaign.toml`` (the campaign
file: docs/campaign.md).

Where: the demo's flight-control system has fixed gains, which suit some 100-400 lbf/ft² of
dynamic pressure, so no one altitude spans Mach 0.4 to 0.9 cleanly. Lower than 30,000 ft the
pitch loop runs out of damping at high Mach on the untouched airframe already (at 10,000 ft
it is unstable by Mach 0.8, at 20,000 ft its damping is 0.06 at Mach 0.9; at 25,000 ft the
Mach 0.9 flight with the transonic truth diverges). At 30,000 and 35,000 ft Mach 0.4 trims at
12-15 degrees of alpha, where the paper's doublets take the airframe past what its linear
model describes (flight and model disagree there for reasons of their own, which would hide
the transonic trend), so the campaign flies Mach 0.5 to 0.9 (alpha 10 degrees and below).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from overplot.aircraft.model import FlightCondition
from overplot.aircraft.transonic import DEMO_TRANSONIC, TransonicLaw
from overplot.errors import TrimError
from overplot.sim.pilot import Script, demo_sequence
from overplot.sim.run import Flight, fly, frame_period_s
from overplot.sim.sinks import TELEMETRY_SCHEMA, TelemetrySinks, truth_path, write_truth

CAMPAIGN_AIRCRAFT = "demo"
CAMPAIGN_MACHS = (0.5, 0.6, 0.7, 0.8, 0.9)
CAMPAIGN_ALTITUDES_FT = (30_000.0, 35_000.0)
NEXT_MACHS = (0.95,)
"""The planned next test points: beyond the flown ones, at every campaign altitude."""
CAMPAIGN_DURATION_S = 38.0
"""The paper's maneuvers at every point (``pilot.demo_sequence``): pitch doublets and a rap
(x29-fig6), then a lateral pulse and doublet and a rudder doublet (x29-fig7), and 4 s of quiet
after the last, so that its maneuver closes before the data end."""
CAMPAIGN_NAME = "demo-envelope"
CARDS_FILE = "cards.toml"
CAMPAIGN_FILE = "campaign.toml"
FLIGHTS_FOLDER = "flights"


@dataclass(frozen=True)
class CampaignPoint:
    """One test point of the campaign: the card's name and its flight condition."""

    name: str
    mach: float
    alt_ft: float

    @property
    def condition(self) -> FlightCondition:
        return FlightCondition(alt_ft=self.alt_ft, mach=self.mach)


def point_name(mach: float, alt_ft: float) -> str:
    """``DEMO-M050-H30K``: the aircraft, Mach in hundredths, altitude in thousands of feet."""
    return f"DEMO-M{round(mach * 100):03d}-H{round(alt_ft / 1000):02d}K"


def campaign_points(
    machs: Sequence[float] = CAMPAIGN_MACHS,
    altitudes_ft: Sequence[float] = CAMPAIGN_ALTITUDES_FT,
) -> list[CampaignPoint]:
    """The test points at every Mach of ``machs`` and altitude of ``altitudes_ft``, by altitude."""
    return [CampaignPoint(point_name(m, h), m, h) for h in altitudes_ft for m in machs]


@dataclass
class CampaignFlights:
    """What ``fly_campaign`` wrote: the flights by test point, the points left out and why."""

    folder: Path
    flights: dict[str, Path] = field(default_factory=dict)
    """By flight (the file's stem: the test point's name, with ``-S01``... when it has
    several sorties), its file."""
    testpoints: dict[str, str] = field(default_factory=dict)
    """By flight, its test point."""
    left_out: dict[str, str] = field(default_factory=dict)
    next_points: list[CampaignPoint] = field(default_factory=list)

    @property
    def campaign_file(self) -> Path:
        return self.folder / CAMPAIGN_FILE


def _card(point: CampaignPoint) -> str:
    return (
        f"[[testpoint]]\nname = {json.dumps(point.name)}\naircraft = "
        f"{json.dumps(CAMPAIGN_AIRCRAFT)}\nmach = {point.mach:g}\nalt_ft = {point.alt_ft:g}\n"
        f'axes = ["longitudinal", "lateral"]\ndrive = "stick"\n'
        f"dt_s = {frame_period_s(CAMPAIGN_AIRCRAFT):g}\n"
    )


def cards_text(points: Sequence[CampaignPoint]) -> str:
    """The test-point cards (DESIGN.md format) of ``points``: the models the bank builds are
    of the untouched airframe, which is how the discrepancy shows."""
    head = (
        "# The demo campaign's test points (overplot sim --campaign). The simulator flew them\n"
        "# with its transonic truth (aircraft/transonic.py); these cards build the untouched\n"
        "# airframe's models.\n\n"
    )
    return head + "\n".join(_card(p) for p in points)


def campaign_text(
    flights: Sequence[tuple[str, Path]], folder: Path, next_points: Sequence[str]
) -> str:
    """The campaign file (docs/campaign.md's format) of ``flights`` (test point, flight
    file inside ``folder``) and the planned ``next_points``."""
    lines = [
        "[campaign]",
        f"name = {json.dumps(CAMPAIGN_NAME)}",
        f"cards = {json.dumps(CARDS_FILE)}",
        'trend_against = "mach"',
        "",
    ]
    for number, (testpoint, path) in enumerate(flights, start=1):
        lines += [
            "[[flight]]",
            f'name = "flight-{number:0{max(2, len(str(len(flights))))}d}"',
            f"file = {json.dumps(path.relative_to(folder).as_posix())}",
            f"testpoint = {json.dumps(testpoint)}",
            "",
        ]
    for testpoint in next_points:
        lines += ["[[next]]", f"testpoint = {json.dumps(testpoint)}", ""]
    return "\n".join(lines)


def fly_campaign(
    folder: Path,
    *,
    points: Sequence[CampaignPoint] | None = None,
    next_points: Sequence[CampaignPoint] | None = None,
    plan: Script | None = None,
    truth: TransonicLaw = DEMO_TRANSONIC,
    fast: bool = True,
    seed: int = 0,
    instrumented: bool = True,
    sorties: int = 1,
    sortie_s: float | None = None,
    on_point: Callable[[CampaignPoint, str | None], None] | None = None,
) -> CampaignFlights:
    """Fly ``plan`` (None: ``demo_sequence(CAMPAIGN_DURATION_S)``) at every test point with
    the transonic ``truth`` and write the campaign into ``folder``.

    A point that does not trim, or whose flight diverges, is left out (its reason, with the
    trim's residual, in ``left_out``); ``on_point(point, reason)`` is told of each point as
    it ends (``reason`` None when flown). ``fast``: as fast as the machine goes, otherwise
    paced in real time. Every flight has its own seed (``seed`` plus its number).

    ``sorties``: flights per test point (each flown from its own trim with its own seed);
    ``sortie_s``: each flight's ``plan`` flown once and its frames repeated end to end to
    this length, as a sortie repeats its maneuvers with quiet between (the plan's last
    seconds are quiet), so that long flights cost the simulator one plan each.
    """
    points = campaign_points() if points is None else points
    if next_points is None:
        next_points = campaign_points(NEXT_MACHS, sorted({p.alt_ft for p in points}))
    plan = demo_sequence(CAMPAIGN_DURATION_S) if plan is None else plan
    dt_s = frame_period_s(CAMPAIGN_AIRCRAFT)
    flights_folder = folder / FLIGHTS_FOLDER
    flights_folder.mkdir(parents=True, exist_ok=True)
    result = CampaignFlights(folder, next_points=list(next_points))
    flown_order: list[tuple[str, Path]] = []
    for number, (point, sortie) in enumerate((p, k) for p in points for k in range(1, sorties + 1)):
        name = point.name if sorties == 1 else f"{point.name}-S{sortie:02d}"
        path = flights_folder / f"{name}.parquet"
        reason = None
        try:
            flight, written = _fly_sortie(
                plan, point, path, dt_s, sortie_s=sortie_s, seed=seed + number,
                instrumented=instrumented, fast=fast, truth=truth,
            )  # fmt: skip
        except (TrimError, RuntimeError) as exc:  # cannot trim, or diverged
            reason = str(exc)
        if reason is None:
            flight.truth["testpoint"] = point.name
            if written is not None:
                flight.truth["sortie"] = written
            write_truth(truth_path(path), flight.truth)
            result.flights[name] = path
            result.testpoints[name] = point.name
            flown_order.append((point.name, path))
        else:
            path.unlink(missing_ok=True)
            result.left_out[name] = reason
        if on_point is not None:
            on_point(point, reason)
    flown = [p for p in points if p.name in result.testpoints.values()]
    (folder / CARDS_FILE).write_text(cards_text([*flown, *next_points]), encoding="utf-8")
    result.campaign_file.write_text(
        campaign_text(flown_order, folder, [p.name for p in next_points]), encoding="utf-8"
    )
    return result


def _fly_sortie(
    plan: Script, point: CampaignPoint, path: Path, dt_s: float, *, sortie_s: float | None,
    seed: int, instrumented: bool, fast: bool, truth: TransonicLaw,
) -> tuple[Flight, dict[str, float] | None]:  # fmt: skip
    """One flight into ``path``: ``plan`` flown at ``point``, its frames repeated end to end
    to ``sortie_s`` when given (then also the repetition's period and count, for the truth)."""
    sinks = TelemetrySinks(TELEMETRY_SCHEMA, frame_rate_hz=1.0 / dt_s, out=path)
    frames: list[tuple[float, Mapping[str, float]]] = []
    try:
        flight = fly(
            plan,
            aircraft=CAMPAIGN_AIRCRAFT,
            condition=point.condition,
            seed=seed,
            instrumented=instrumented,
            realtime=not fast,
            on_frame=sinks.send if sortie_s is None else lambda t, v: frames.append((t, v)),
            transonic=truth,
        )
        if sortie_s is None or not frames:
            return flight, None
        period_s = round(frames[-1][0] - frames[0][0] + dt_s, 9)
        repeats = max(1, math.ceil(sortie_s / period_s))
        for k in range(repeats):
            for t_s, values in frames:
                if t_s - frames[0][0] + k * period_s < sortie_s:
                    sinks.send(round(t_s + k * period_s, 9), values)
        return flight, {"period_s": period_s, "repeats": repeats, "duration_s": sortie_s}
    finally:
        sinks.close()
