"""The batch path: a whole flight at once, with the live path's results (``compare.replay``,
the reference: the same predictions to rounding, events, maneuvers, metrics and verdicts).

What the live engine decides frame by frame is found per initialize with the same rules
(``replay.at_trim_rows`` for the trim over the flight's arrays; a maneuver's start and end and the
next initialize by one compiled walk of the ticks, ``batch_decisions``); each segment's
linear predictions are one lifted batch simulation (``lti.simulate_cut``); the detectors
(``compare.batch_events``, ``batch_surfaces``) are the live ones' rules over every segment at
once, in compiled walks of the flight's ticks; the metrics are the live ones' over arrays, in
one compiled pass (``compare.batch_scores``).

A flight the batch path does not cover (frames out of order or repeated, a new stream, a gap
the live session would bridge or be lost in, more than one schema, a model input the flight
lacks) raises ``NotBatchableError`` with the reason: run it on the live path.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from overplot.channels import PILOT_CONTROLS, SURFACES
from overplot.compare.batch_decisions import REASONS, decide_segment
from overplot.compare.batch_events import flight_divergences
from overplot.compare.batch_rules import minus_trims, segment_ticks, trimmed_frames
from overplot.compare.batch_scores import Stacked, score_stacked_sets
from overplot.compare.batch_surfaces import ordered, surface_events
from overplot.compare.detectors import Event
from overplot.compare.maneuver import (
    DEFAULT_THRESHOLDS,
    END_OF_DATA,
    MAX_MANEUVER_S,
    Maneuver,
)
from overplot.compare.noise import noise_rms_rows
from overplot.compare.nonlinear import nonlinear_predictors
from overplot.compare.predictors import Predictor
from overplot.compare.replay import TrimWatcher, at_trim_rows
from overplot.compare.saturation import PositionNoise
from overplot.compare.scoring import document
from overplot.compare.session import ComparisonSession
from overplot.lti.card import ModelCard
from overplot.lti.simulate import simulate_cut
from overplot.lti.statespace import FloatArray
from overplot.telemetry.frame import Frame

INIT_WINDOW_S = 0.5  # replay's initialize: the mean over the half second up to the frame


class NotBatchableError(Exception):
    """The flight has what only the live path handles (the message says what)."""


@dataclass(frozen=True)
class FlightArrays:
    """A flight's frames as arrays: times (frames,), values (frames, channels)."""

    t_s: FloatArray
    names: tuple[str, ...]
    values: FloatArray

    @classmethod
    def of(cls, frames: Iterable[Frame]) -> FlightArrays:
        kept = list(frames)
        if not kept:
            raise NotBatchableError("no frames")
        schema = kept[0].schema
        if any(f.schema is not schema and f.schema.names != schema.names for f in kept):
            raise NotBatchableError("more than one schema")
        t = np.array([f.t_s for f in kept], dtype=np.float64)
        return cls(t, tuple(schema.names), np.vstack([f.values for f in kept]).astype(float))

    def columns(self) -> dict[str, FloatArray]:
        return {n: self.values[:, i] for i, n in enumerate(self.names)}


@dataclass
class BatchRun:
    """What the batch path leaves: the metrics document (``replay --metrics-json``'s), the
    events and maneuvers, and every tick's arrays (for plots and the modes' fits)."""

    metrics: dict[str, Any]
    events: list[Event]
    maneuvers: list[Maneuver]
    initializations: list[float]
    t_s: FloatArray
    number: np.ndarray[Any, np.dtype[np.int64]]
    flight: dict[str, FloatArray]  # measured minus trim
    measured: dict[str, FloatArray]  # absolute, at the ticks
    predicted: dict[str, dict[str, FloatArray]] = field(default_factory=dict)
    spans: list[tuple[int, int]] = field(default_factory=list)  # each maneuver's ticks
    dt_s: float = 0.0


def check_batchable(flight: FlightArrays, dt_s: float, lost_after_s: float) -> None:
    """Refuse what the live session would judge otherwise than a plain stream."""
    steps = np.diff(flight.t_s)
    if steps.size and not np.all(steps > 0):
        raise NotBatchableError("frames repeated, out of order or a new stream")
    if steps.size and float(np.max(steps)) > min(1.5 * dt_s, lost_after_s):
        raise NotBatchableError("a gap in the data (bridged or lost, live)")


def batch_replay(
    frames: Iterable[Frame] | FlightArrays,
    cards: Mapping[str, ModelCard],
    *,
    max_maneuver_s: float = MAX_MANEUVER_S,
    nonlinear: bool = False,
) -> BatchRun:
    """``replay(frames, cards, nonlinear=nonlinear)``'s results, computed over arrays; the
    nonlinear prediction (where the aircraft has one) is the live predictor's, stepped over
    the ticks (it has no batch form)."""
    flight = frames if isinstance(frames, FlightArrays) else FlightArrays.of(frames)
    stepped = nonlinear_predictors(cards) if nonlinear else []
    session = ComparisonSession(cards, predictors=stepped, max_maneuver_s=max_maneuver_s)
    dt = session.dt_s
    check_batchable(flight, dt, session.lost_after_s)
    wanted = {*session.channels, *PILOT_CONTROLS, *SURFACES}
    for card in cards.values():
        missing = [i for i in card.model.inputs if i not in flight.names]
        if missing:
            raise NotBatchableError(f"no channel {', '.join(missing)} for the {card.axis} model")
        wanted |= set(card.model.inputs)
    for predictor in stepped:
        if missing := [i for i in predictor.inputs if i not in flight.names]:
            raise NotBatchableError(f"no channel {', '.join(missing)} for the {predictor.source}")
        wanted |= set(predictor.inputs)
    columns = flight.columns()
    t = flight.t_s
    trimmed = trimmed_frames(t, at_trim_rows(columns), TrimWatcher().quiet_s)
    history = session.history.maxlen or 2
    k0 = int(np.argmax(trimmed)) if trimmed.any() else -1
    trim_names = [n for n in flight.names if n in wanted]
    trim_at = [flight.names.index(n) for n in trim_names]
    decide = _Decisions.of(session, flight, trim_names, trimmed, max_maneuver_s)
    windows: list[FloatArray] = []
    trims: list[dict[str, float]] = []
    decided: list[tuple[int, int, list[list[int]]]] = []  # first frame, ticks, maneuvers
    while k0 >= 0:
        # the frames held (``history``) within the half second: t is increasing, a slice
        lo = max(k0 - history + 1, int(np.searchsorted(t, t[k0] - INIT_WINDOW_S - 1e-9)), 0)
        window = np.ascontiguousarray(flight.values[lo : k0 + 1, trim_at].T)  # rows: channels
        mean = _window_mean(window)
        size, next_init, found = decide(k0, mean)
        windows.append(window)
        trims.append(dict(zip(trim_names, mean.tolist(), strict=True)))
        decided.append((k0, size, found))
        k0 = next_init
    firsts = np.array([k for k, _, _ in decided], dtype=np.int64)
    sizes = np.array([n for _, n, _ in decided], dtype=np.int64)
    ticks, values = segment_ticks(t, flight.values, firsts, sizes, dt)
    segments: list[_Segment] = []
    count, at = 0, 0
    for (k, size, found), trim in zip(decided, trims, strict=True):
        maneuvers = []
        for s, e, why in found:
            count += 1
            t_end, ended = (ticks[at + e], REASONS[why]) if e < size else (t[-1], END_OF_DATA)
            maneuvers.append(Maneuver(count, float(ticks[at + s]), float(t_end), ended))
        spans = [(s, e) for s, e, _ in found]
        cut = slice(at, at + size)
        segments.append(_Segment(float(t[k]), ticks[cut], trim, maneuvers, spans))
        at += size
    surfaces = [s for s in session.rate_surfaces if s in trim_names]
    at_surface = [trim_names.index(s) for s in surfaces]
    for size in {w.shape[1] for w in windows}:  # the noise of windows alike in one call
        alike = [k for k, w in enumerate(windows) if w.shape[1] == size]
        stacked = np.stack([windows[k] for k in alike])  # (windows, channels, samples)
        noise = noise_rms_rows(stacked.reshape(-1, size)).reshape(len(alike), -1)
        # ``detection.surface_noise`` of the windows' frames, a surface a row
        position = PositionNoise.rows(stacked[:, at_surface].reshape(-1, size))
        each = len(surfaces)
        for i, (k, row) in enumerate(zip(alike, noise.tolist(), strict=True)):
            segments[k].noise = dict(zip(trim_names, row, strict=True))
            got = dict(zip(surfaces, position[i * each : (i + 1) * each], strict=True))
            segments[k].surface_noise = {
                s: got.get(s, PositionNoise()) for s in session.rate_surfaces
            }
    return _assemble(session, cards, stepped, flight, segments, values.T)


@dataclass
class _Segment:
    """One initialize to the next: its ticks, trim, maneuvers (start, end tick indices)."""

    t_init: float
    ticks: FloatArray
    trim: dict[str, float]
    maneuvers: list[Maneuver]
    spans: list[tuple[int, int]]  # each maneuver's first tick and its ending tick (excluded)
    noise: dict[str, float] = field(default_factory=dict)
    surface_noise: dict[str, Any] = field(default_factory=dict)


def _window_mean(window: FloatArray) -> FloatArray:
    """``np.nanmean(window, axis=1)``, to the bit: with no NaN it is the rows' sum over
    their length (the same pairwise sum), without nanmean's masks and copies."""
    mean: FloatArray = window.sum(axis=1) / window.shape[1]
    if np.isnan(mean).any():
        mean = np.nanmean(window, axis=1)
    return mean


@dataclass(frozen=True)
class _Decisions:
    """The engine's decisions after each initialize (``decide_segment``), with what every
    initialize shares found once: the channels that start a maneuver, their thresholds."""

    flight: FlightArrays
    trimmed: np.ndarray[Any, np.dtype[np.bool_]]
    columns: np.ndarray[Any, np.dtype[np.int64]]  # the watched channels in the flight
    in_trim: np.ndarray[Any, np.dtype[np.int64]]  # and in the trimmed channels
    thresholds: FloatArray
    dt_s: float
    quiet_s: float
    max_s: float

    @classmethod
    def of(
        cls,
        session: ComparisonSession,
        flight: FlightArrays,
        trim_names: Sequence[str],
        trimmed: np.ndarray[Any, np.dtype[np.bool_]],
        max_s: float,
    ) -> _Decisions:
        triggers = PILOT_CONTROLS if any(k in trim_names for k in PILOT_CONTROLS) else SURFACES
        watched = [c for c in triggers if c in trim_names]  # the decision's channels
        return cls(
            flight, trimmed,
            np.array([flight.names.index(c) for c in watched], dtype=np.int64),
            np.array([list(trim_names).index(c) for c in watched], dtype=np.int64),
            np.array([DEFAULT_THRESHOLDS.get(c, math.inf) for c in watched]),
            session.dt_s, session.maneuvers.quiet_s, max_s,
        )  # fmt: skip

    def __call__(self, k0: int, trim: FloatArray) -> tuple[int, int, list[list[int]]]:
        """The initialize at frame ``k0`` with the trim ``trim`` (of the trimmed channels),
        as the engine decides: its number of ticks, the frame of the next initialize (-1:
        none) and its maneuvers (first tick, ending tick, reason)."""
        if k0 == self.flight.t_s.size - 1:  # initialized on the last frame: no tick follows
            return 0, -1, []
        size, next_init, found = decide_segment(
            self.flight.t_s, self.flight.values, self.columns, trim[self.in_trim],
            self.thresholds, self.trimmed, k0, self.dt_s, self.quiet_s, self.max_s,
        )  # fmt: skip
        return size, next_init, found.tolist()


def _assemble(
    session: ComparisonSession,
    cards: Mapping[str, ModelCard],
    stepped: Sequence[Predictor],
    flight: FlightArrays,
    segments: list[_Segment],
    rows: FloatArray,
) -> BatchRun:
    """Predictions, events and metrics of every segment, put together as the live run's:
    whole-flight arrays, each segment a slice of them (``rows``: every channel at the
    segments' ticks end to end, a channel a row)."""
    channels = session.channels
    sizes = [seg.ticks.size for seg in segments]
    starts = np.cumsum([0, *sizes[:-1]]).tolist()
    cuts = [slice(a, a + n) for a, n in zip(starts, sizes, strict=True)]
    total = sum(sizes)
    t = _concatenate([seg.ticks for seg in segments])
    measured = dict(zip(flight.names, rows, strict=True))
    # measured minus trim, of the channels read so: the models' and predictors' inputs and
    # the flight's (every segment trims the same channels), each segment's trim off its ticks
    read = {*session.flight_channels, *(i for c in cards.values() for i in c.model.inputs)}
    read |= {i for p in stepped for i in p.inputs}
    trimmed = [c for c in segments[0].trim if c in read] if segments else []
    # the scored channels first, in order: their rows are the kernels' measured matrix
    names = [*(c for c in channels if c in trimmed), *(c for c in trimmed if c not in channels)]
    trims = np.array([[seg.trim[c] for c in names] for seg in segments]).reshape(-1, len(names))
    at = np.array([flight.names.index(c) for c in names], dtype=np.int64)
    offsets = minus_trims(rows, at, trims, np.asarray(starts, dtype=np.int64))
    delta = dict(zip(names, offsets, strict=True))
    # every prediction written once into its row: the scored (source, channel) pairs first
    # (the kernels' guess matrix), then the outputs only the detectors read
    pairs = [(s, c) for s in session.sources for c in channels]
    row_of = {pair: r for r, pair in enumerate(pairs)}
    for pair in [*(("linear", c) for card in cards.values() for c in card.model.outputs),
                 *((p.source, c) for p in stepped for c in p.outputs)]:  # fmt: skip
        row_of.setdefault(pair, len(row_of))
    written = np.empty((len(row_of), total))
    predicted: dict[str, dict[str, FloatArray]] = {}
    for card in cards.values():  # every segment of a card in one lifted run
        u = np.column_stack([delta[i] for i in card.model.inputs])
        y = simulate_cut(card.model, u, starts, deadbands=card.deadbands)
        into = [row_of["linear", c] for c in card.model.outputs]
        written[into] = y.T  # one transposing copy: an output's ticks contiguous
        predicted.setdefault("linear", {}).update(
            {c: written[r] for c, r in zip(card.model.outputs, into, strict=True)}
        )
    for predictor in stepped:
        parts = [_stepped(predictor, seg.trim, {c: v[cut] for c, v in delta.items()})
                 for seg, cut in zip(segments, cuts, strict=True)]  # fmt: skip
        predicted[predictor.source] = {}
        for c in predictor.outputs:
            out = written[row_of[predictor.source, c]]
            predicted[predictor.source][c] = out
            if parts:
                np.concatenate([p[c] for p in parts], out=out)
    for (source, c), r in row_of.items():  # a pair no predictor has: NaN, as live
        if c not in predicted.get(source, {}):
            written[r] = math.nan
    nan = np.full(total, math.nan)
    flight_delta = {c: delta.get(c, nan) for c in session.flight_channels}
    flight_pred = {s: {c: written[row_of[s, c]] for c in channels} for s in session.sources}
    stacked = Stacked(
        session.sources, pairs, list(channels),
        offsets[: len(channels)] if names[: len(channels)] == list(channels) else
        np.vstack([flight_delta[c] for c in channels]),
        written[: len(pairs)],
    )  # fmt: skip
    number = np.zeros(total, dtype=np.int64)
    maneuvers: list[Maneuver] = []
    spans: list[tuple[int, int]] = []
    for a, seg in zip(starts, segments, strict=True):
        for m, (s, e) in zip(seg.maneuvers, seg.spans, strict=True):
            number[a + s : a + e] = m.number
            spans.append((a + s, a + e))
        maneuvers += seg.maneuvers
    events: list[Event] = []
    if segments:  # the divergences and the surfaces' events of every segment at once
        diverged = flight_divergences(
            session, t, {c: flight_delta[c] for c in session.flight_channels if c in delta},
            {s: {c: v for c, v in per.items() if c in channels} for s, per in predicted.items()},
            starts, [s for s, _ in spans], [seg.noise for seg in segments],
        )  # fmt: skip
        found = surface_events(
            session.detection.limits, session.dt_s, t, measured, predicted, starts,
            [seg.trim for seg in segments], [seg.surface_noise for seg in segments],
        )  # fmt: skip
        events = ordered(found, diverged, starts)
    run = BatchRun(
        metrics={},
        events=events,
        maneuvers=maneuvers,
        initializations=[seg.t_init for seg in segments],
        t_s=t,
        number=number,
        flight=flight_delta,
        measured=measured,
        predicted=flight_pred,
        spans=spans,
        dt_s=session.dt_s,
    )
    run.metrics = batch_metrics(session, run, stacked)
    return run


def _stepped(
    predictor: Predictor, trim: Mapping[str, float], delta: Mapping[str, FloatArray]
) -> dict[str, FloatArray]:
    """A predictor with no batch form, stepped over a segment's ticks as the session does."""
    predictor.reset(trim)
    columns = [delta[name].tolist() for name in predictor.inputs]
    rows = [
        predictor.step(dict(zip(predictor.inputs, values, strict=True)))
        for values in zip(*columns, strict=True)
    ]
    return {c: np.array([r[c] for r in rows], dtype=float) for c in predictor.outputs}


def _concatenate(parts: list[FloatArray]) -> FloatArray:
    return np.concatenate(parts) if parts else np.zeros(0)


def batch_metrics(
    session: ComparisonSession, run: BatchRun, stacked: Stacked | None = None
) -> dict[str, Any]:
    """The metrics document of a batch run (``scoring.document``, the live one's format):
    every maneuver's metrics in one compiled pass over the arrays (``batch_kernels``);
    ``stacked``: the run's arrays as the kernels take them (stacked here when not given)."""
    tolerances = {c: t for card in session.cards.values() for c, t in card.tolerances.items()}
    if stacked is None:
        nan = np.full(run.t_s.size, math.nan)
        stacked = Stacked.of({c: run.flight.get(c, nan) for c in session.channels}, run.predicted)
    (whole,), each = score_stacked_sets(
        stacked, [[(0, run.t_s.size)], run.spans], tolerances=tolerances, dt_s=session.dt_s
    )
    return document(
        testpoint=session.testpoint,
        init_t=run.initializations[-1] if run.initializations else None,
        initializations=run.initializations,
        frames=int(run.t_s.size),
        events=run.events,
        whole=whole,
        maneuvers=list(zip(run.maneuvers, each, strict=True)),
    )
