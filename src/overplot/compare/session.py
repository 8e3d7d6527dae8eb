"""The comparison session: initialize, predict, pair, detect, at the models' frame rate.

Per frame received, in this order, and why:

1. Judge the frame's source time (``telemetry.continuity``, the one judgment live and in
   replay): a duplicate or a frame a little out of order is refused and counted (the models
   march forward in time and must never be stepped twice or backwards); a frame that starts a
   new stream (the time went back by more than a tolerance, for a few frames: a restarted
   source, the next recording) ends the old one: its maneuver ends (``new stream``), its
   events close, its trim and history are dropped, and the session waits for a new
   initialize on the new stream's data.
2. Keep it in the history, initialized or not: ``initialize`` takes its trim from there.
3. Uninitialized or lost: nothing to predict; stop here.
4. A gap longer than ``lost_after_s``: the session is lost and waits for a new initialize (a
   model run across a long hole would compare nothing real). A shorter gap is bridged:
   the ticks inside it are interpolated and flagged, and a ``dropout`` event is kept.
5. For each model tick (``t_init + k dt``) up to this frame: the measured channels at the
   tick (interpolated when telemetry runs at another rate); inputs minus trim drive every
   predictor; measured minus trim is paired with each prediction.
6. The session's ``Detection`` (``compare.detection``) on the measured surfaces: their rates
   (for display), rate saturation from the position differences and position limits, and
   the predictions' demands past those limits.
7. The maneuver lifecycle, so that the frame that starts a maneuver belongs to it; a
   maneuver that has lasted ``max_maneuver_s`` is closed there as ``too long``.
8. Divergence of each prediction against its tolerance band last, after the bands restart
   with a maneuver that starts, so that a maneuver's band is its own from its first tick (the
   paired frame carries the half-widths: what the display draws is what was judged).

An initialize during a maneuver ends it first (``halted_by`` ``initialize``), its events
closed, so that it is kept in ``finished`` like any other and scored on the models that
flew it.
"""

from __future__ import annotations

import math
from collections import Counter, deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from overplot.channels import PILOT_CONTROLS, SURFACES
from overplot.compare.detection import Detection, surface_noise
from overplot.compare.detectors import DIVERGENCE_HOLD_S, Event
from overplot.compare.maneuver import (
    END_OF_DATA,
    MAX_MANEUVER_S,
    Maneuver,
    ManeuverState,
    ManeuverTracker,
)
from overplot.compare.noise import noise_rms
from overplot.compare.predictors import LinearPredictor, Predictor
from overplot.lti.card import ModelCard, SurfaceLimits, Tolerance
from overplot.telemetry.continuity import Continuity, Verdict
from overplot.telemetry.frame import Frame


@dataclass(frozen=True, slots=True)
class PairedFrame:
    """One model tick: measured minus trim beside each source's prediction."""

    t_s: float
    maneuver: int  # 0 outside a maneuver
    flight: dict[str, float]
    predicted: dict[str, dict[str, float]]  # source -> channel -> value
    rates_dps: dict[str, float]  # surface -> rate at t_s - rate_delay_s
    bridged: bool = False
    # every channel at the tick, absolute, as the predictors were driven (interpolated
    # between frames): what a display shows of the channels no model predicts
    measured: dict[str, float] = field(default_factory=dict)
    # channel -> half-width of its tolerance band at the tick, in the channel's unit: what
    # the divergence detector held each prediction against
    bands: dict[str, float] = field(default_factory=dict)


@dataclass
class SessionCounters:
    frames: int = 0
    paired: int = 0
    new_streams: int = 0
    rejected: Counter[str] = field(default_factory=Counter)


class ComparisonSession:
    """Compares one test point's models with the flight data, frame by frame."""

    def __init__(
        self,
        cards: Mapping[str, ModelCard],
        *,
        predictors: Sequence[Predictor] = (),
        history_s: float = 5.0,
        lost_after_s: float = 1.0,
        quiet_s: float = 3.0,
        max_maneuver_s: float = MAX_MANEUVER_S,
        divergence_hold_s: float = DIVERGENCE_HOLD_S,
    ) -> None:
        if not cards:
            raise ValueError("a session needs at least one model card")
        self.cards = dict(cards)
        self.testpoint = next(iter(cards.values())).testpoint
        self.dt_s = next(iter(cards.values())).dt_s
        self.predictors: list[Predictor] = [LinearPredictor(c) for c in cards.values()]
        self.predictors += list(predictors)
        self.lost_after_s = lost_after_s
        self.history: deque[Frame] = deque(maxlen=max(2, round(history_s / self.dt_s) * 2))
        self.trim: dict[str, float] = {}
        self.noise: dict[str, float] = {}  # rms per channel, from the trim window
        self.t_init: float | None = None
        self.maneuvers = ManeuverTracker(quiet_s=quiet_s, max_s=max_maneuver_s)
        self.finished: list[Maneuver] = []
        self.initializations: list[float] = []  # the source time of every initialize
        self.events: list[Event] = []
        self.counters = SessionCounters()
        self.continuity = Continuity()
        self.verdict = Verdict.TAKEN  # on the last frame processed
        # the first of ``events`` and of ``finished`` in the current stream
        self._stream_events_from = self._stream_finished_from = 0
        self._next_tick = 0
        self._last: Frame | None = None
        limits: dict[str, SurfaceLimits] = {}
        tolerances: dict[str, Tolerance] = {}
        for card in cards.values():
            limits |= card.limits
            tolerances |= card.tolerances
        self.channels = tuple(
            dict.fromkeys(
                c for p in self.predictors for c in p.outputs if not c.endswith("_rate_dps")
            )
        )
        self.sources = tuple(dict.fromkeys(p.source for p in self.predictors))
        self.detection = Detection(
            limits,
            tolerances,
            channels=self.channels,
            sources=self.sources,
            dt_s=self.dt_s,
            divergence_hold_s=divergence_hold_s,
        )
        self.rate_delay_s = self.detection.rate_delay_s

    @property
    def flight_channels(self) -> tuple[str, ...]:
        """The measured channels a paired frame carries: the predicted ones, the surfaces and
        the pilot's controls (what the hard copies and the quick look need)."""
        return tuple(dict.fromkeys([*self.channels, *self.rate_surfaces, *PILOT_CONTROLS]))

    @property
    def rate_surfaces(self) -> tuple[str, ...]:
        """The surfaces whose rates are estimated (those with limits on a card)."""
        return self.detection.rate_surfaces

    # -- the operator's actions ----------------------------------------------------------
    def initialize(self, t_s: float | None = None, *, window_s: float = 0.5) -> dict[str, float]:
        """Capture the trim (mean over ``window_s`` up to ``t_s``; 0 s: that frame alone)
        and start the models from zero. Can be repeated any time: a maneuver in progress
        ends first (``halted_by`` ``initialize``, at the last frame). Returns the trim."""
        if not self.history:
            raise RuntimeError("no flight data yet to initialize from")
        self._close_events()  # the old models' comparisons end with them
        self._finish(self.maneuvers.arm(self._ended_at()))
        t_s = self.history[-1].t_s if t_s is None else t_s
        span = [f for f in self.history if t_s - window_s - 1e-9 <= f.t_s <= t_s + 1e-9]
        if not span:
            span = [min(self.history, key=lambda f: abs(f.t_s - t_s))]
        wanted = {
            *self.channels,
            *(i for p in self.predictors for i in p.inputs),
            *PILOT_CONTROLS,
            *SURFACES,
        }
        schema = span[-1].schema
        self.trim = {
            name: float(np.nanmean([f.values[f.schema.index(name)] for f in span]))
            for name in schema.names
            if name in wanted
        }
        self.noise = {
            name: noise_rms([f.values[f.schema.index(name)] for f in span]) for name in self.trim
        }
        for predictor in self.predictors:
            predictor.reset(self.trim)
        self.t_init = t_s
        self._next_tick = 0
        self.detection.reset(self.trim, surface_noise(span, self.rate_surfaces), self.noise)
        self.initializations.append(t_s)
        return dict(self.trim)

    def halt(self) -> Maneuver | None:
        """The operator halts the maneuver in progress."""
        if self._last is None:
            return None
        return self._finish(self.maneuvers.halt(self._ended_at()))

    def _ended_at(self) -> float:
        """When a maneuver ended now ends: at its last paired frame, the last model tick (a
        tick's time is rounded, a frame's is not: ``k * dt`` may lie an ulp beyond the tick of
        its own time, and a maneuver read back must end at its last frame); the last frame's
        time before any tick."""
        if self.t_init is None or self._next_tick == 0:
            return self.history[-1].t_s
        return round(self.t_init + (self._next_tick - 1) * self.dt_s, 9)

    # -- per frame -------------------------------------------------------------------------
    def process(self, frame: Frame) -> list[PairedFrame]:
        """Take one frame; return the paired frames of the model ticks it completes."""
        self.verdict = verdict = self.continuity.judge(frame.t_s)  # 1.
        if not verdict.taken:
            self.counters.rejected[verdict.value] += 1
            return []
        if verdict is Verdict.NEW_STREAM:
            self._new_stream()
        last = self._last
        self.counters.frames += 1
        self.history.append(frame)  # 2.
        self._last = frame
        if self.t_init is None or self.maneuvers.state in (ManeuverState.IDLE, ManeuverState.LOST):
            return []  # 3.
        gap = frame.t_s - last.t_s if last is not None else 0.0
        if gap > self.lost_after_s:  # 4.
            self._finish(self.maneuvers.lose(last.t_s if last else frame.t_s))
            self.events.append(
                Event(
                    "dropout",
                    "*",
                    last.t_s if last else frame.t_s,
                    frame.t_s,
                    detail="lost: initialize again",
                )
            )
            return []
        bridged = gap > 1.5 * self.dt_s
        if bridged and last is not None:
            self.events.append(Event("dropout", "*", last.t_s, frame.t_s, detail="bridged"))
        out = []
        while (
            tick := round(self.t_init + self._next_tick * self.dt_s, 9)
        ) <= frame.t_s + 1e-9:  # 5.
            if tick < (last.t_s if last else tick) - 1e-9:
                self._next_tick += 1
                continue
            measured = self._measured_at(tick, last, frame)
            out.append(self._pair(tick, measured, bridged))
            self._next_tick += 1
        return out

    def _new_stream(self) -> None:
        """What was taken from the old stream is void (step 1)."""
        self._close_events()
        self._finish(self.maneuvers.new_stream(self._last.t_s if self._last else math.nan))
        self.history.clear()
        self.trim = {}
        self.noise = {}
        self.t_init = None
        self._next_tick = 0
        self._last = None
        self.detection.reset({})
        self._stream_events_from = len(self.events)
        self._stream_finished_from = len(self.finished)
        self.counters.new_streams += 1

    @property
    def stream_events(self) -> list[Event]:
        """The events of the current stream (those before it are at another stream's times)."""
        return self.events[self._stream_events_from :]

    @property
    def stream_finished(self) -> list[Maneuver]:
        """The maneuvers finished in the current stream."""
        return self.finished[self._stream_finished_from :]

    def _measured_at(self, tick: float, last: Frame | None, frame: Frame) -> dict[str, float]:
        if last is None or abs(frame.t_s - tick) < 1e-9 or frame.schema is not last.schema:
            return dict(zip(frame.schema.names, frame.values.tolist(), strict=True))
        w = (tick - last.t_s) / (frame.t_s - last.t_s)
        values = last.values + w * (frame.values - last.values)
        return dict(zip(frame.schema.names, values.tolist(), strict=True))

    def _pair(self, tick: float, measured: dict[str, float], bridged: bool) -> PairedFrame:
        trim = self.trim
        delta = {k: v - trim[k] for k, v in measured.items() if k in trim}
        predicted: dict[str, dict[str, float]] = {}
        for predictor in self.predictors:
            try:
                inputs = {name: delta[name] for name in predictor.inputs}
            except KeyError as missing:
                self.counters.rejected[f"missing input {missing}"] += 1
                continue
            predicted.setdefault(predictor.source, {}).update(predictor.step(inputs))
        rates = self.detection.surfaces(tick, measured, predicted, self.events)  # 6.
        # The pilot's controls say when a maneuver starts; the surfaces only where the
        # telemetry carries no pilot inputs (the flight-control system moves them on its own).
        triggers = PILOT_CONTROLS if any(k in delta for k in PILOT_CONTROLS) else SURFACES
        started, finished = self.maneuvers.update(  # 7.
            tick, {k: delta[k] for k in triggers if k in delta}
        )
        if started:
            self.detection.restart_bands()
        bands = self.detection.diverge(tick, delta, predicted, self.events)  # 8.
        self._finish(finished)
        current = self.maneuvers.current
        self.counters.paired += 1
        flight = {c: delta[c] for c in self.flight_channels if c in delta}
        number = current.number if current else 0
        return PairedFrame(tick, number, flight, predicted, rates, bridged, measured, bands)

    def _finish(self, finished: Maneuver | None) -> Maneuver | None:
        if finished is not None:
            self.finished.append(finished)
        return finished

    def _close_events(self) -> None:
        self.detection.finish(self.events)

    def close(self) -> None:
        """End of data: close open events and the maneuver in progress."""
        self._close_events()
        if self._last is not None:
            self._finish(self.maneuvers.halt(self._last.t_s, END_OF_DATA))
