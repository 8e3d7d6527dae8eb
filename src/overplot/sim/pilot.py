"""The scripted pilot: doublets, pulses, raps, 3-2-1-1 and frequency sweeps, with a little
human shaping and tremor, the named scripts that reproduce the paper's maneuvers, one for
identifying any aircraft (``lateral-doublets``), and one fault: ``held-pedal``, an input held
longer than a maneuver may last.

Stick convention: ``stick_pitch_in`` positive aft (pull, nose up), ``stick_roll_in`` positive
right, ``pedal_in`` positive right (nose right).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from overplot.channels import PILOT_CONTROLS

KINDS = ("doublet", "pulse", "rap", "3211", "sweep")


@dataclass(frozen=True)
class Input:
    """One pilot input on one control.

    ``width_s`` is the pulse width, the half period of a doublet, the unit of a 3-2-1-1; a
    sweep goes from ``f0_hz`` to ``f1_hz`` over ``width_s``.
    """

    kind: str
    control: str
    start_s: float
    amplitude_in: float
    width_s: float
    f0_hz: float = 0.2
    f1_hz: float = 2.0

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"input kind must be one of {KINDS}, got {self.kind!r}")
        if self.control not in PILOT_CONTROLS:
            raise ValueError(f"input control must be one of {PILOT_CONTROLS}, got {self.control!r}")
        if not self.width_s > 0:
            raise ValueError(f"width_s must be positive, got {self.width_s}")

    @property
    def duration_s(self) -> float:
        return {"doublet": 2.0, "3211": 7.0}.get(self.kind, 1.0) * self.width_s

    @property
    def end_s(self) -> float:
        return self.start_s + self.duration_s

    def ideal(self, t_s: float) -> float:
        """The input as a pilot would draw it: square edges, before human shaping."""
        tau = t_s - self.start_s
        if tau < 0.0 or tau >= self.duration_s:
            return 0.0
        if self.kind in ("pulse", "rap"):
            return self.amplitude_in
        if self.kind == "doublet":
            return self.amplitude_in if tau < self.width_s else -self.amplitude_in
        if self.kind == "3211":
            units = tau / self.width_s  # +3, -2, +1, -1 units
            return self.amplitude_in * (
                1.0 if units < 3 else -1.0 if units < 5 else 1.0 if units < 6 else -1.0
            )
        # Linear sweep: instantaneous frequency f0 + (f1 - f0) tau / T.
        rate = (self.f1_hz - self.f0_hz) / self.duration_s
        return self.amplitude_in * math.sin(
            2.0 * math.pi * (self.f0_hz * tau + 0.5 * rate * tau * tau)
        )


@dataclass(frozen=True)
class Script:
    """A named sequence of pilot inputs flown from a trimmed test point."""

    name: str
    description: str
    duration_s: float
    inputs: tuple[Input, ...]
    vt_fps: float = 600.0
    alt_ft: float = 10000.0


def _x29_fig6() -> Script:
    # Seed paper, Fig. 6: a fast pitch doublet at 5 s, a slower one at 7 s, both repeated a
    # few seconds later, and a sharp nose-down rap at 18 s (which rate-saturated a surface).
    doublets = [
        Input("doublet", "stick_pitch_in", start, 0.8, half)
        for start, half in ((5.0, 0.3), (7.0, 0.7), (10.5, 0.3), (12.5, 0.7))
    ]
    rap = Input("rap", "stick_pitch_in", 18.0, -3.0, 0.15)
    return Script("x29-fig6", "pitch doublets (fast, slow, repeated) and a nose-down rap",
                  22.0, (*doublets, rap))  # fmt: skip


def _x29_fig7() -> Script:
    # Seed paper, Fig. 7: a lateral stick pulse at 2.5 s, a lateral doublet from 4.8 s and a
    # directional (rudder) doublet from 7.5 s.
    return Script(
        "x29-fig7", "lateral stick pulse and doublet, then a rudder doublet", 12.0,
        (Input("pulse", "stick_roll_in", 2.5, 0.6, 0.5),
         Input("doublet", "stick_roll_in", 4.8, 0.6, 0.6),
         Input("doublet", "pedal_in", 7.5, 0.5, 0.8)),
    )  # fmt: skip


def _pitch_3211() -> Script:
    return Script("pitch-3211", "a 3-2-1-1 on the pitch stick", 12.0,
                  (Input("3211", "stick_pitch_in", 2.0, 0.5, 0.4),))  # fmt: skip


def _pitch_sweep() -> Script:
    return Script("pitch-sweep", "a pitch frequency sweep, 0.2 to 2 Hz", 35.0,
                  (Input("sweep", "stick_pitch_in", 2.0, 0.3, 30.0),))  # fmt: skip


def _lateral_doublets() -> Script:
    # For identifying any aircraft's lateral-directional derivatives: an aileron (stick)
    # doublet, then, once its response has died out, a rudder (pedal) doublet; 4 s of quiet
    # trim before each, so that each is a maneuver of its own (analysis.windows).
    return Script(
        "lateral-doublets", "an aileron doublet, then a rudder doublet, quiet trim before each",
        36.0,
        (Input("doublet", "stick_roll_in", 4.0, 0.6, 1.0),
         Input("doublet", "pedal_in", 20.0, 0.5, 1.5)),
    )  # fmt: skip


def _short_raps() -> Script:
    # Raps just past what the elevator's rate limit allows: each holds it there for 50 to
    # 100 ms (75 and 100 ms: three and four frames at 40 Hz, as a real actuator's saturation
    # often lasts), which a smoothed rate blurs; quiet trim between.
    return Script("short-raps", "a rap and a pull, each rate-saturating the elevator briefly",
                  10.0, (Input("rap", "stick_pitch_in", 2.0, -1.9, 0.15),
                         Input("rap", "stick_pitch_in", 6.0, 2.2, 0.15)))  # fmt: skip


def _long_rap() -> Script:
    # A harder rap: the elevator on its rate limit for 300 ms.
    return Script("long-rap", "a nose-down rap holding the elevator on its rate limit 300 ms",
                  6.0, (Input("rap", "stick_pitch_in", 2.0, -2.6, 0.3),))  # fmt: skip


def _held_pedal() -> Script:
    # Not a test maneuver: a pedal held off centre for 12 s (a foot resting on it, a stuck
    # control), so the maneuver it starts never goes quiet; the engine closes it as too long
    # once it has lasted its maximum length (``--max-maneuver-s`` below 12 s).
    return Script("held-pedal", "the pedal held right for 12 s from 2 s, then released", 20.0,
                  (Input("pulse", "pedal_in", 2.0, 0.3, 12.0),))  # fmt: skip


def demo_sequence(duration_s: float) -> Script:
    """``x29-fig6`` then ``x29-fig7``, repeating for ``duration_s``, flown without a new trim
    in between: the demo's flight."""
    cycle = [_x29_fig6(), _x29_fig7()]
    inputs: list[Input] = []
    t0 = 0.0
    while t0 < duration_s:
        for part in cycle:
            inputs += [
                replace(i, start_s=i.start_s + t0)
                for i in part.inputs
                if i.start_s + t0 + i.duration_s <= duration_s
            ]
            t0 += part.duration_s
    return Script("x29-demo", "x29-fig6 then x29-fig7, repeating", duration_s, tuple(inputs))


SCRIPTS: dict[str, Script] = {
    s.name: s
    for s in (
        _x29_fig6(),
        _x29_fig7(),
        _pitch_3211(),
        _pitch_sweep(),
        _lateral_doublets(),
        _short_raps(),
        _long_rap(),
        _held_pedal(),
        demo_sequence(34.0),
    )
}


def script(name: str) -> Script:
    try:
        return SCRIPTS[name]
    except KeyError:
        raise KeyError(f"no script {name!r}; the scripts are {sorted(SCRIPTS)}") from None


class Pilot:
    """Flies a script: the ideal inputs through a neuromuscular lag, plus seeded tremor.

    The lag (``shaping_tau_s``) rounds the square edges as a hand does; the tremor is small
    (``tremor_in`` rms, 8-12 Hz), below the stick deadband, so the flight-control system does
    not see it but the telemetered stick does.
    """

    def __init__(self, plan: Script, *, dt_s: float, seed: int = 0,
                 shaping_tau_s: float = 0.03, tremor_in: float = 0.005) -> None:  # fmt: skip
        self.script = plan
        self.dt_s = dt_s
        self._alpha = 1.0 - math.exp(-dt_s / shaping_tau_s)
        self._shaped = dict.fromkeys(PILOT_CONTROLS, 0.0)
        self._rng = np.random.default_rng(seed)
        self._tremor_in = tremor_in
        self._tremor_phase = self._rng.uniform(0, 2 * math.pi, size=len(PILOT_CONTROLS))
        self._tremor_hz = self._rng.uniform(8.0, 12.0, size=len(PILOT_CONTROLS))

    def controls(self, t_s: float) -> dict[str, float]:
        """The pilot's controls at source time ``t_s`` (called once per frame, in order)."""
        out = {}
        for i, control in enumerate(PILOT_CONTROLS):
            ideal = sum(inp.ideal(t_s) for inp in self.script.inputs if inp.control == control)
            self._shaped[control] += self._alpha * (ideal - self._shaped[control])
            tremor = self._tremor_in * math.sqrt(2.0) * math.sin(
                2.0 * math.pi * self._tremor_hz[i] * t_s + self._tremor_phase[i]
            ) if self._tremor_in else 0.0  # fmt: skip
            out[control] = self._shaped[control] + tremor
        return out
