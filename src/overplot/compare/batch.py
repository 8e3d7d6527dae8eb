"""The batch path: a whole flight at once, with the live path's results (``compare.replay``,
the reference: the same predictions to rounding, events, maneuvers, metrics and verdicts).

What the live engine decides frame by frame is found per initialize from arrays, with the
same rules (``replay.at_trim`` for the trim, ``maneuver.any_moving``, ``too_long`` and
``gone_quiet`` for a maneuver's start and end); each segment's linear predictions are one
lifted batch simulation (``lti.simulate``); the detectors (``compare.batch_events``) are the
live ones, fed only the ticks where their conditions can change; the metrics are the live
ones' over arrays, in one compiled pass (``compare.batch_scores``).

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
from overplot.compare.batch_events import SegmentTicks, flight_divergences, segment_events
from overplot.compare.batch_rules import at_ticks, maneuver_spans, trimmed_frames
from overplot.compare.batch_scores import score_span_sets
from overplot.compare.detectors import Event
from overplot.compare.maneuver import (
    DEFAULT_THRESHOLDS,
    END_OF_DATA,
    MAX_MANEUVER_S,
    Maneuver,
    any_moving,
)
from overplot.compare.noise import noise_rms_rows
from overplot.compare.nonlinear import nonlinear_predictors
from overplot.compare.predictors import Predictor
from overplot.compare.replay import TrimWatcher, at_trim
from overplot.compare.saturation import PositionNoise
from overplot.compare.scoring import document
from overplot.compare.session import ComparisonSession
from overplot.lti.card import ModelCard
from overplot.lti.simulate import simulate_segments
from overplot.lti.statespace import FloatArray
from overplot.telemetry.frame import Frame

INIT_WINDOW_S = 0.5  # replay's initialize: the mean over the half second up to the frame
FIRST_TICKS = 1024  # a segment's first look ahead, 25.6 s at 40 Hz (doubled until its end)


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
    trimmed = trimmed_frames(t, at_trim(columns), TrimWatcher().quiet_s)
    history = session.history.maxlen or 2
    segments: list[_Segment] = []
    count = 0
    k0 = int(np.argmax(trimmed)) if trimmed.any() else -1
    trim_names = [n for n in flight.names if n in wanted]
    trim_at = [flight.names.index(n) for n in trim_names]
    windows: list[FloatArray] = []
    while k0 >= 0:
        span = np.arange(max(0, k0 - history + 1), k0 + 1)
        span = span[t[span] >= t[k0] - INIT_WINDOW_S - 1e-9]
        window = np.ascontiguousarray(flight.values[span][:, trim_at].T)  # rows: channels
        trim = dict(zip(trim_names, np.nanmean(window, axis=1).tolist(), strict=True))
        segment = _decide(session, flight, columns, trimmed, k0, trim, count, max_maneuver_s)
        segment.surface_noise = {  # ``detection.surface_noise`` of the window's frames
            s: PositionNoise.of(window[trim_names.index(s)].tolist() if s in trim_names else [])
            for s in session.rate_surfaces
        }
        windows.append(window)
        count += len(segment.maneuvers)
        segments.append(segment)
        k0 = segment.next_init
    for size in {w.shape[1] for w in windows}:  # the noise of windows alike in one call
        alike = [k for k, w in enumerate(windows) if w.shape[1] == size]
        noise = noise_rms_rows(np.vstack([windows[k] for k in alike])).reshape(len(alike), -1)
        for k, row in zip(alike, noise.tolist(), strict=True):
            segments[k].noise = dict(zip(trim_names, row, strict=True))
    return _assemble(session, cards, stepped, flight, segments)


@dataclass
class _Segment:
    """One initialize to the next: its ticks, trim, maneuvers (start, end tick indices)."""

    t_init: float
    ticks: FloatArray
    measured: dict[str, FloatArray]
    trim: dict[str, float]
    maneuvers: list[Maneuver]
    spans: list[tuple[int, int]]  # each maneuver's first tick and its ending tick (excluded)
    next_init: int  # the frame of the next initialize (-1: none)
    values: FloatArray  # every channel at the ticks (ticks, channels): ``measured``'s columns
    noise: dict[str, float] = field(default_factory=dict)
    surface_noise: dict[str, Any] = field(default_factory=dict)


def _decide(
    session: ComparisonSession,
    flight: FlightArrays,
    columns: Mapping[str, FloatArray],
    trimmed: np.ndarray[Any, np.dtype[np.bool_]],
    k0: int,
    trim: Mapping[str, float],
    count: int,
    max_s: float,
) -> _Segment:
    """The maneuvers of one initialize and the frame of the next, as the engine decides."""
    t, dt = flight.t_s, session.dt_s
    t_init = float(t[k0])
    if k0 == len(t) - 1:  # initialized on the last frame: no tick follows
        empty = {c: np.zeros(0) for c in flight.names}
        return _Segment(
            t_init, np.zeros(0), empty, dict(trim), [], [], -1, np.zeros((0, len(flight.names)))
        )
    quiet_s = session.maneuvers.quiet_s
    triggers = PILOT_CONTROLS if any(k in trim for k in PILOT_CONTROLS) else SURFACES
    watched = [c for c in triggers if c in trim]  # the decision's channels
    n = FIRST_TICKS
    while True:
        # every channel at once: the segment's values are a prefix of these ticks' (the
        # same arithmetic a sample), read once instead of again for the ticks kept
        ticks, values = at_ticks(t, flight.values, t_init, dt, k0, n)
        delta = {c: values[:, flight.names.index(c)] - trim[c] for c in watched}
        moving = np.broadcast_to(
            np.asarray(any_moving(delta, DEFAULT_THRESHOLDS), dtype=bool), ticks.shape
        )
        spans, reasons = maneuver_spans(ticks, moving, quiet_s, max_s)
        # the last tick each frame after the initialize processed
        reach = int(np.searchsorted(t, ticks[-1] + 1e-9, side="right")) + 1 if ticks.size else 0
        frames = np.arange(k0 + 1, min(len(t), max(reach, k0 + 1)))
        last = np.searchsorted(ticks, t[frames] + 1e-9, side="right") - 1
        inside = np.zeros(ticks.size + 1, dtype=np.int64)
        for s, e in spans:
            inside[s] += 1
            inside[min(e, ticks.size)] -= 1
        busy = np.cumsum(inside)[np.maximum(last, 0)] > 0
        ended = last >= spans[0][1] if spans else np.zeros(last.size, dtype=bool)
        whole = ticks.size < n  # the ticks reach the end of the data
        ok = trimmed[frames] & ended & ~busy & ((last < ticks.size - 1) | whole)
        if ok.any() or whole:
            break
        n *= 2
    next_init = int(frames[np.argmax(ok)]) if np.any(ok) else -1
    end = int(last[np.argmax(ok)]) + 1 if np.any(ok) else ticks.size
    maneuvers: list[Maneuver] = []
    kept: list[tuple[int, int]] = []
    for (s, e), why in zip(spans, reasons, strict=True):
        if s >= end:
            break
        number = count + len(maneuvers) + 1
        if e < end:
            maneuvers.append(Maneuver(number, float(ticks[s]), float(ticks[e]), why))
        else:  # open at the end of the data
            maneuvers.append(Maneuver(number, float(ticks[s]), float(t[-1]), END_OF_DATA))
        kept.append((s, min(e, end)))
    values = values[:end]
    cut = {c: values[:, i] for i, c in enumerate(flight.names)}
    return _Segment(t_init, ticks[:end], cut, dict(trim), maneuvers, kept, next_init, values)


def _assemble(
    session: ComparisonSession,
    cards: Mapping[str, ModelCard],
    stepped: Sequence[Predictor],
    flight: FlightArrays,
    segments: list[_Segment],
) -> BatchRun:
    """Predictions, events and metrics of every segment, put together as the live run's."""
    nan = math.nan
    channels, sources = session.channels, session.sources
    flight_channels = session.flight_channels
    parts_t, parts_n = [], []
    parts_flight: dict[str, list[FloatArray]] = {c: [] for c in flight_channels}
    parts_pred: dict[str, dict[str, list[FloatArray]]] = {
        s: {c: [] for c in channels} for s in sources
    }
    events: list[Event] = []
    maneuvers: list[Maneuver] = []
    spans: list[tuple[int, int]] = []
    offset = 0
    deltas = [{c: seg.measured[c] - seg.trim[c] for c in seg.trim} for seg in segments]
    outputs = {  # every segment of a card in one lifted run
        axis: simulate_segments(
            card.model,
            [np.column_stack([d[i] for i in card.model.inputs]) for d in deltas],
            deadbands=card.deadbands,
        )
        for axis, card in cards.items()
    }
    every: list[dict[str, dict[str, FloatArray]]] = []
    for index, (seg, delta) in enumerate(zip(segments, deltas, strict=True)):
        size = seg.ticks.size
        predicted: dict[str, dict[str, FloatArray]] = {}
        for axis, card in cards.items():
            y = outputs[axis][index]
            out = predicted.setdefault("linear", {})
            out.update({c: y[:, i] for i, c in enumerate(card.model.outputs)})
        for predictor in stepped:
            predicted.setdefault(predictor.source, {}).update(_stepped(predictor, seg, delta))
        every.append(predicted)
        number = np.zeros(size, dtype=np.int64)
        for m, (s, e) in zip(seg.maneuvers, seg.spans, strict=True):
            number[s:e] = m.number
        maneuvers += seg.maneuvers
        spans += [(offset + s, offset + e) for s, e in seg.spans]
        offset += size
        parts_t.append(seg.ticks)
        parts_n.append(number)
        for c in flight_channels:
            parts_flight[c].append(delta.get(c, np.full(size, nan)))
        for source in sources:
            for c in channels:
                got = predicted.get(source, {})
                parts_pred[source][c].append(got.get(c, np.full(size, nan)))
    cat = _concatenate
    # every channel in one copy, not one a channel: rows of (channels, ticks), contiguous
    rows = np.concatenate([seg.values.T for seg in segments], axis=1) if segments else None
    flight_delta = {c: cat(v) for c, v in parts_flight.items()}
    flight_pred = {s: {c: cat(v) for c, v in per.items()} for s, per in parts_pred.items()}
    starts = np.cumsum([0] + [seg.ticks.size for seg in segments[:-1]]).tolist()
    if segments:  # the divergences of every segment at once, then each one's surfaces
        have = (deltas[0], every[0])  # the channels and predictions every segment has
        diverged = flight_divergences(
            session, cat(parts_t),
            {c: flight_delta[c] for c in flight_channels if c in have[0]},
            {s: {c: flight_pred[s][c] for c in per if c in channels} for s, per in have[1].items()},
            starts, [s for s, _ in spans], [seg.noise for seg in segments],
        )  # fmt: skip
        index_of = np.searchsorted(starts, [i for i, _, _ in diverged], side="right") - 1
        per_segment: list[list[tuple[int, int, Event]]] = [[] for _ in segments]
        for k, (i, sub, event) in zip(index_of.tolist(), diverged, strict=True):
            per_segment[k].append((i - starts[k], sub, event))
    for k, seg in enumerate(segments):
        events += segment_events(
            session,
            SegmentTicks(seg.ticks, seg.measured, every[k], seg.trim),
            seg.noise,
            seg.surface_noise,
            per_segment[k],
        )
    run = BatchRun(
        metrics={},
        events=events,
        maneuvers=maneuvers,
        initializations=[seg.t_init for seg in segments],
        t_s=cat(parts_t),
        number=np.concatenate(parts_n) if parts_n else np.zeros(0, dtype=np.int64),
        flight=flight_delta,
        measured=dict(
            zip(flight.names, rows if rows is not None else flight.values[:0].T, strict=True)
        ),
        predicted=flight_pred,
        spans=spans,
        dt_s=session.dt_s,
    )
    run.metrics = batch_metrics(session, run)
    return run


def _stepped(
    predictor: Predictor, seg: _Segment, delta: Mapping[str, FloatArray]
) -> dict[str, FloatArray]:
    """A predictor with no batch form, stepped over a segment's ticks as the session does."""
    predictor.reset(seg.trim)
    columns = [delta[name].tolist() for name in predictor.inputs]
    rows = [
        predictor.step(dict(zip(predictor.inputs, values, strict=True)))
        for values in zip(*columns, strict=True)
    ]
    return {c: np.array([r[c] for r in rows], dtype=float) for c in predictor.outputs}


def _concatenate(parts: list[FloatArray]) -> FloatArray:
    return np.concatenate(parts) if parts else np.zeros(0)


def batch_metrics(session: ComparisonSession, run: BatchRun) -> dict[str, Any]:
    """The metrics document of a batch run (``scoring.document``, the live one's format):
    every maneuver's metrics in one compiled pass over the arrays (``batch_kernels``)."""
    tolerances = {c: t for card in session.cards.values() for c, t in card.tolerances.items()}
    nan = np.full(run.t_s.size, math.nan)
    flight = {c: run.flight.get(c, nan) for c in session.channels}
    dt = session.dt_s
    (whole,), each = score_span_sets(
        flight, run.predicted, [[(0, run.t_s.size)], run.spans], tolerances=tolerances, dt_s=dt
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
