"""One flight of a campaign -> its rows: every maneuver run through the engine's replay path
(the live path, ``compare.file_run``: the reference), per channel and source its metrics and
verdict, the excited mode's frequency and damping for the flight and each model (the quick
look's fit, ``analysis.quicklook``), the flight condition, and, asked, the identified
derivatives (``campaign.identified``).

A row is a plain dict (what a Dask worker sends back and ``campaign.table`` writes): one per
maneuver, channel and source (``flight``, ``linear``, ``nonlinear``). The metrics are the
metrics JSON's (``replay --metrics-json``) on the model sources; on the flight's row only
what belongs to the flight (``noise_rms``, ``excited``). The mode's columns are filled on the
rows of the channel the mode was fitted from, the condition on every row.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from overplot.aircraft.registry import make_aircraft
from overplot.analysis.quicklook import axis_modes
from overplot.bank.bank import ModelBank
from overplot.campaign.identified import identified_columns
from overplot.campaign.plan import ABSCISSAE, Flight
from overplot.channels import PILOT_CONTROLS, Schema
from overplot.compare.batch import BatchRun, NotBatchableError, batch_replay
from overplot.compare.file_run import check_channels, run_flight_file
from overplot.compare.nonlinear import nonlinear_aircraft
from overplot.compare.replay import ManeuverResult, replay
from overplot.errors import ModelError
from overplot.fcs.compiled_loop import compilable_airframe
from overplot.lti.card import ModelCard
from overplot.record import PREROLL_S, MarkerEntry, read_recording
from overplot.telemetry.channel_map import ChannelMap
from overplot.telemetry.frame import Frame
from overplot.telemetry.sources import open_frames

METRIC_FIELDS = ("tic", "rms", "max_abs", "within_tolerance", "noise_rms", "excited", "verdict")
"""The metrics JSON's fields a campaign row carries, per channel and model source."""
FLIGHT_FIELDS = ("noise_rms", "excited")
"""The fields that belong to the measured trace itself (the flight's row)."""

MODE_OF_CONTROL = {
    "stick_pitch_in": "short_period",
    "stick_roll_in": "roll",
    "pedal_in": "dutch_roll",
    "elevator_deg": "short_period",
    "aileron_deg": "roll",
    "rudder_deg": "dutch_roll",
}
"""The mode a maneuver shows, by the control the pilot moved most (surfaces where the file
has no pilot's controls)."""
QUICKLOOK_AXIS = {"short_period": "pitch", "dutch_roll": "dutch_roll", "roll": "roll"}


@dataclass(frozen=True)
class ManeuverModes:
    """What a maneuver showed, worked out as it ended: its mode (None: no control moved,
    or the fit failed, ``why``), the channel it was fitted from, per source (wn, zeta, tau,
    the fit's R^2: the roll mode's wn is its real pole, 1 / tau, with no zeta), and the mean
    measured flight condition over the maneuver."""

    mode: str | None
    channel: str | None
    fits: dict[str, tuple[float, float | None, float | None, float]]
    condition: dict[str, float]
    why: str = ""


def maneuver_modes(result: ManeuverResult) -> ManeuverModes:
    """The mode a maneuver excited, fitted on the flight and on each model's prediction (its
    frames, with their pre-roll, from the live path)."""
    own = [p for p in result.paired if p.maneuver == result.maneuver.number]
    condition = {
        c: float(np.nanmean([p.measured.get(c, np.nan) for p in own])) if own else np.nan
        for c in ABSCISSAE
    }
    frames = result.paired
    t = np.array([p.t_s for p in frames])
    flight = (
        {c: np.array([p.flight.get(c, np.nan) for p in frames]) for c in frames[0].flight}
        if frames
        else {}
    )
    predicted = {
        s: {
            c: np.array([p.predicted.get(s, {}).get(c, np.nan) for p in frames])
            for c in result.session.channels
        }
        for s in result.session.sources
    }
    return modes_of(t, flight, predicted, condition)


def batch_modes(run: BatchRun, index: int) -> ManeuverModes:
    """``maneuver_modes`` of a batch run's maneuver ``index``: the same frames (the
    maneuver's ticks and the live engine's pre-roll before them) from the run's arrays."""
    a, b = run.spans[index]
    start = max(0, a - round(PREROLL_S / run.dt_s))
    condition = {
        c: float(np.nanmean(run.measured[c][a:b])) if c in run.measured and b > a else np.nan
        for c in ABSCISSAE
    }
    flight = {c: v[start:b] for c, v in run.flight.items() if c in run.measured}
    predicted = {s: {c: v[start:b] for c, v in per.items()} for s, per in run.predicted.items()}
    return modes_of(run.t_s[start:b], flight, predicted, condition)


def modes_of(
    t: np.ndarray,
    flight: Mapping[str, np.ndarray],
    predicted: Mapping[str, Mapping[str, np.ndarray]],
    condition: dict[str, float],
) -> ManeuverModes:
    """The mode the controls moved most excited, fitted on the flight and each source."""
    moved = {c: float(np.ptp(flight[c])) for c in MODE_OF_CONTROL if c in flight and flight[c].size}
    pilot = {c: v for c, v in moved.items() if c in PILOT_CONTROLS and v > 0}
    pool = pilot or {c: v for c, v in moved.items() if v > 0}
    if not pool:
        return ManeuverModes(None, None, {}, condition, "no control moved")
    mode = MODE_OF_CONTROL[max(pool, key=lambda c: pool[c])]
    responses: dict[str, Mapping[str, np.ndarray]] = {"flight": flight, **predicted}
    try:
        found = axis_modes(t, flight, responses, axis=QUICKLOOK_AXIS[mode])
    except (ModelError, ValueError, np.linalg.LinAlgError) as exc:
        return ManeuverModes(mode, None, {}, condition, str(exc))
    fits: dict[str, tuple[float, float | None, float | None, float]] = {}
    for source, m in found.modes.items():
        if m.at_bound:  # the fit ran to the edge of its range: no estimate of this mode
            continue
        if mode != "roll":
            fits[source] = (m.wn_radps, m.zeta, None, m.quality)
        elif m.pole_radps:  # a real pole: its frequency is its magnitude, it has no zeta
            fits[source] = (m.pole_radps, None, 1.0 / m.pole_radps, m.quality)
    return ManeuverModes(mode, found.channel, fits, condition)


def recording_frames(folder: Path) -> Iterator[Frame]:
    """The frames of an overplot recording, as it recorded them (its first stream)."""
    columns = read_recording(folder).frames
    names = [c for c in columns if c != "t"]
    schema = Schema.of(names)
    values = np.column_stack([np.asarray(columns[c], dtype=np.float64) for c in names])
    for t_s, row in zip(columns["t"], values, strict=True):
        yield Frame(float(t_s), schema, row.copy())


@dataclass
class FlightRun:
    """What one flight's task sends back: its rows, and how it ran: ``path`` (``batch`` or
    ``live``), ``live_reason`` (why the batch path left it to the live one: the
    ``NotBatchableError``'s message; None when asked for ``--live`` or batched),
    ``nonlinear_compiled`` (whether the nonlinear prediction flew the compiled closed loop;
    None: no nonlinear prediction) and ``markers`` (the engineers' markers of a recording:
    ``t_s``, ``text`` and the ``maneuver`` they fall in, or None)."""

    rows: list[dict[str, Any]]
    path: str = "batch"
    live_reason: str | None = None
    nonlinear_compiled: bool | None = None
    markers: list[dict[str, Any]] = field(default_factory=list)

    def how(self) -> dict[str, Any]:
        """How it ran, as the campaign's ``--json`` gives it per flight."""
        return {
            "path": self.path,
            "live_reason": self.live_reason,
            "nonlinear_compiled": self.nonlinear_compiled,
            "markers": self.markers,
        }


def nonlinear_compiled(cards: Mapping[str, ModelCard], *, nonlinear: bool) -> bool | None:
    """Whether the nonlinear prediction of ``cards`` flies the compiled closed loop (None:
    there is none, or it was not asked for)."""
    aircraft = nonlinear_aircraft(cards) if nonlinear else None
    # the airframe's kind, as the predictor asks it (no predictor built only to ask)
    return None if aircraft is None else compilable_airframe(make_aircraft(aircraft))


def recording_markers(folder: Path, maneuvers: list[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """A recording's markers in time order, each with the engine's maneuver it falls in (or
    its pre-roll; as ``Recording.markers_in``), None between maneuvers."""
    found = sorted(read_recording(folder).entries(MarkerEntry), key=lambda m: m.t)
    return [
        {
            **m.to_dict(),
            "maneuver": next(
                (x["number"] for x in maneuvers if m.within(x["t_start"], x["t_end"])), None
            ),
        }
        for m in found
    ]


def _run(
    flight: Flight, cards: Mapping[str, ModelCard], *, live: bool, nonlinear: bool
) -> tuple[dict[str, Any], dict[int, Any], str | None]:
    """The flight through the engine at one test point's cards: the metrics document, per
    maneuver its modes, and why it ran live when the batch path refused it (None
    otherwise). The batch path (``compare.batch``) by default; the live path (``live``, the
    reference; and any flight the batch path leaves to it)."""
    reason = None
    if not live:
        try:
            return (*_batch(flight, cards, nonlinear=nonlinear), None)
        except NotBatchableError as exc:
            reason = str(exc)  # what only the live path handles: it runs there
    found: dict[int, ManeuverModes] = {}

    def on_maneuver(result: ManeuverResult) -> None:
        found[result.maneuver.number] = maneuver_modes(result)

    if flight.path.is_dir():
        frames = list(recording_frames(flight.path))
        check_channels(str(flight.path), frames[0].schema if frames else None, cards)
        run = replay(frames, cards, nonlinear=nonlinear, on_maneuver=on_maneuver)
        return run.metrics, found, reason
    _, metrics = run_flight_file(
        flight.path, cards, channel_map=flight.channel_map, on_maneuver=on_maneuver,
        nonlinear=nonlinear,
    )  # fmt: skip
    return metrics, found, reason


def _batch(
    flight: Flight, cards: Mapping[str, ModelCard], *, nonlinear: bool
) -> tuple[dict[str, Any], dict[int, Any]]:
    """``_run`` on the batch path: the same checks of the flight first, as ``run_frames``."""
    extra: dict[str, Any] = {}
    if flight.path.is_dir():
        frames = list(recording_frames(flight.path))
        check_channels(str(flight.path), frames[0].schema if frames else None, cards)
    else:
        opened = open_frames(
            flight.path, ChannelMap.load(flight.channel_map) if flight.channel_map else None
        )
        opened.check()
        check_channels(str(flight.path), opened.schema(), cards)
        frames, extra = list(opened), {"input": opened.input.to_dict()}
    run = batch_replay(frames, cards, nonlinear=nonlinear)
    modes = {m.number: batch_modes(run, i) for i, m in enumerate(run.maneuvers)}
    return {**run.metrics, **extra}, modes


def flight_rows(
    flight: Flight, bank: Path, *, identify: bool = False, live: bool = False,
    nonlinear: bool = True,
) -> list[dict[str, Any]]:  # fmt: skip
    """Every row of one flight (``flight_run``'s)."""
    return flight_run(flight, bank, identify=identify, live=live, nonlinear=nonlinear).rows


def flight_run(
    flight: Flight, bank: Path, *, identify: bool = False, live: bool = False,
    nonlinear: bool = True,
) -> FlightRun:  # fmt: skip
    """Every row of one flight and how it ran (one flight in memory: what a campaign's task
    does); on the batch path unless ``live``; with the nonlinear prediction unless not
    ``nonlinear``."""
    models = ModelBank(bank)
    rows: list[dict[str, Any]] = []
    result = FlightRun(rows, path="live" if live else "batch")
    maneuvers: list[Mapping[str, Any]] = []
    for testpoint in dict.fromkeys([flight.testpoint, *flight.maneuver_testpoints.values()]):
        try:
            cards = models.cards(testpoint)
        except KeyError as exc:
            raise ModelError(f"flight {flight.name}: {exc.args[0]}") from None
        metrics, modes, reason = _run(flight, cards, live=live, nonlinear=nonlinear)
        if reason is not None:  # one test point's run refused: the flight ran live
            result.path, result.live_reason = "live", reason
        compiled = nonlinear_compiled(cards, nonlinear=nonlinear)
        if compiled is not None:
            result.nonlinear_compiled = compiled and result.nonlinear_compiled is not False
        numbers = [
            m["number"]
            for m in metrics["maneuvers"]
            if flight.testpoint_of(m["number"]) == testpoint
        ]
        identified = identified_columns(flight, cards, numbers, metrics) if identify else {}
        for maneuver in metrics["maneuvers"]:
            if maneuver["number"] in numbers:
                found = modes.get(maneuver["number"])
                rows += _maneuver_rows(flight, testpoint, maneuver, found, identified)
                maneuvers.append(maneuver)
    if flight.path.is_dir():
        result.markers = recording_markers(flight.path, maneuvers)
    return result


def _maneuver_rows(
    flight: Flight,
    testpoint: str,
    maneuver: Mapping[str, Any],
    modes: ManeuverModes | None,
    identified: Mapping[int, Mapping[str, float]],
) -> list[dict[str, Any]]:
    head: dict[str, Any] = {
        "flight": flight.name,
        "testpoint": testpoint,
        "maneuver": maneuver["number"],
        "t_start_s": maneuver["t_start"],
        "t_end_s": maneuver["t_end"],
        "halted_by": maneuver["halted_by"],
        "cut_short": maneuver["cut_short"],
        "mode": modes.mode if modes else None,
        **(modes.condition if modes else dict.fromkeys(ABSCISSAE, np.nan)),
    }
    per_source: dict[str, dict[str, Any]] = maneuver["sources"]
    channels = list(dict.fromkeys(c for per in per_source.values() for c in per))
    rows = []
    for channel in channels:
        first = next(per[channel] for per in per_source.values() if channel in per)
        for source in ("flight", *per_source):
            row = {**head, "channel": channel, "source": source}
            values = first if source == "flight" else per_source[source].get(channel, {})
            for name in METRIC_FIELDS:
                row[name] = (
                    values.get(name) if source != "flight" or name in FLIGHT_FIELDS else None
                )
            fit = modes.fits.get(source) if modes and channel == modes.channel else None
            row["mode_wn_radps"], row["mode_zeta"], row["mode_tau_s"], row["mode_fit_r2"] = (
                fit if fit else (None, None, None, None)
            )
            if source == "flight" and fit:
                row.update(identified.get(maneuver["number"], {}))
            rows.append(row)
    return rows
