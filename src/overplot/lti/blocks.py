"""Flight-control elements as small named state-space blocks.

Each constructor returns a single-input :class:`StateSpace` whose input and output are the
caller's signal names (``q_dps``, ``elevator_cmd_deg``) and whose states are named
``"<name>.<state>"`` after the block, so that they stay unique when many blocks are assembled.
Blocks are continuous unless they take a ``dt_s``. Gains (``k``, ``gain``, ``kp``) are in
output units per input unit; integral gains per second as well.

Every parameter is checked; a bad one raises :class:`~overplot.errors.ModelError` (a
``ValueError``) naming the block, the parameter, what was expected and what came.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Literal

import numpy as np
import scipy.signal

from overplot.errors import ModelError
from overplot.lti.block_checks import choice, fail, finite, integer, positive, siso
from overplot.lti.discretize import tustin
from overplot.lti.statespace import StateSpace

IntegrationMethod = Literal["forward", "backward", "trapezoidal"]
FilterKind = Literal["butterworth", "bessel"]

# Integrator feedthrough in units of k T: forward Euler sees u[k] only at the next sample,
# backward Euler at once, the trapezoid half of it.
_FEEDTHROUGH: dict[str, float] = {"forward": 0.0, "backward": 1.0, "trapezoidal": 0.5}

# Analog low-pass prototypes with their -3 dB point at 1 rad/s, as poles.
_PROTOTYPES: dict[str, Callable[[int], Any]] = {
    "butterworth": lambda n: scipy.signal.buttap(n)[1],
    "bessel": lambda n: scipy.signal.besselap(n, norm="mag")[1],
}


def _second_order(
    where: str, name: str, io: tuple[str, str], wn_radps: float, zeta: float, k: float
) -> StateSpace:
    """``k wn^2 / (s^2 + 2 zeta wn s + wn^2)``; states position and rate (units per second)."""
    wn = positive(where, "wn_radps", wn_radps)
    if finite(where, "zeta", zeta) < 0.0:
        raise fail(where, "zeta", "a damping ratio >= 0", zeta)
    A = [[0.0, 1.0], [-wn * wn, -2.0 * zeta * wn]]
    return siso(name, io, (A, [0.0, k * wn * wn], [1.0, 0.0], 0.0), ["position", "rate"])


def gain(name: str, *, input: str, output: str, k: float) -> StateSpace:
    """A static gain ``y = k u``, no states. A unit conversion belongs at a boundary, not here."""
    return siso(name, (input, output), ([], [], [], finite(f"gain {name!r}", "k", k)), [])


def summing_junction(
    name: str, *, inputs: Mapping[str, float], output: str, dt_s: float | None = None
) -> StateSpace:
    """A static sum ``y = sum(gain_i u_i)`` of named signals, e.g. ``{"q_cmd_dps": 1, "q_dps": -1}``
    for a loop error; no states. The one multi-input block: loops are closed through it.
    ``dt_s`` marks it as part of a discrete law (the flight computer's sums)."""
    where = f"summing_junction {name!r}"
    if not inputs:
        raise fail(where, "inputs", "a mapping of at least one signal to its gain", inputs)
    gains = [finite(where, f"inputs[{signal!r}]", k) for signal, k in inputs.items()]
    return StateSpace(
        np.zeros((0, 0)), np.zeros((0, len(gains))), np.zeros((1, 0)), [gains],
        states=[], inputs=list(inputs), outputs=[output],
        dt_s=None if dt_s is None else positive(where, "dt_s", dt_s),
    )  # fmt: skip


def first_order_lag(
    name: str, *, input: str, output: str, tau_s: float, k: float = 1.0
) -> StateSpace:
    """``k / (tau s + 1)``, time constant ``tau_s`` in s (> 0), DC gain ``k``.

    The one state, ``<name>.output``, is the output itself.
    """
    where = f"first_order_lag {name!r}"
    tau_s, k = positive(where, "tau_s", tau_s), finite(where, "k", k)
    return siso(name, (input, output), ([[-1.0 / tau_s]], [k / tau_s], [1.0], 0.0), ["output"])


def second_order_actuator(
    name: str,
    *,
    input: str,
    output: str,
    rate_output: str | None = None,
    wn_radps: float,
    zeta: float,
) -> StateSpace:
    """An actuator ``wn^2 / (s^2 + 2 zeta wn s + wn^2)`` from command to position.

    States ``<name>.position`` (output units) and ``<name>.rate`` (output units per second).
    With ``rate_output`` (e.g. ``"elevator_rate_dps"``) the rate is a second output, for
    rate-limit monitoring; the limit itself is nonlinear and not part of this model.

    Parameters
    ----------
    wn_radps
        Natural frequency, rad/s (> 0).
    zeta
        Damping ratio (>= 0).
    """
    where = f"second_order_actuator {name!r}"
    sys = _second_order(where, name, (input, output), wn_radps, zeta, 1.0)
    if rate_output is None:
        return sys
    return StateSpace(
        sys.A, sys.B, np.eye(2), np.zeros((2, 1)),
        states=sys.states, inputs=sys.inputs, outputs=[output, rate_output],
    )  # fmt: skip


def lead_lag(
    name: str, *, input: str, output: str, t_lead_s: float, t_lag_s: float, k: float = 1.0
) -> StateSpace:
    """``k (t_lead s + 1) / (t_lag s + 1)``, time constants in s (> 0), feedthrough ``k r``.

    Realized as ``k [r + (1 - r) / (t_lag s + 1)]``, ``r = t_lead / t_lag``; the state
    ``<name>.lag`` is the input through ``1 / (t_lag s + 1)``.
    """
    where = f"lead_lag {name!r}"
    t_lead_s = positive(where, "t_lead_s", t_lead_s)
    t_lag_s = positive(where, "t_lag_s", t_lag_s)
    k, r = finite(where, "k", k), t_lead_s / t_lag_s
    matrices = ([[-1.0 / t_lag_s]], [1.0 / t_lag_s], [k * (1.0 - r)], k * r)
    return siso(name, (input, output), matrices, ["lag"])


def washout(name: str, *, input: str, output: str, tau_s: float) -> StateSpace:
    """A washout ``tau s / (tau s + 1)``, ``tau_s`` in s (> 0).

    The output is the input minus the state ``<name>.lowpass``, the input through
    ``1 / (tau s + 1)``.
    """
    tau_s = positive(f"washout {name!r}", "tau_s", tau_s)
    return siso(name, (input, output), ([[-1.0 / tau_s]], [1.0 / tau_s], [-1.0], 1.0), ["lowpass"])


def notch(
    name: str, *, input: str, output: str, center_hz: float, depth_db: float, width_hz: float
) -> StateSpace:
    """A notch ``(s^2 + 2 zz w0 s + w0^2) / (s^2 + 2 zp w0 s + w0^2)``, ``w0 = 2 pi center_hz``.

    Unity gain at DC and at high frequency; ``|H(j w0)| = zz / zp = 10^(-depth_db / 20)``,
    the least gain at any frequency.

    The width is that of the pole pair, ``zp = width_hz / (2 center_hz)``: ``width_hz`` is
    exactly the distance between the frequencies where a notch of infinite depth (``zz = 0``)
    is 3 dB down, i.e. the -3 dB bandwidth of the band-pass ``2 zp w0 s / (s^2 + 2 zp w0 s +
    w0^2)`` that it subtracts from unity. A notch of finite depth is 3 dB down over a
    slightly narrower band. States ``<name>.lowpass``, ``<name>.bandpass`` (input units).

    Parameters
    ----------
    center_hz
        Centre frequency, Hz (> 0).
    depth_db
        Attenuation at the centre, dB (> 0).
    width_hz
        Width as defined above, Hz (> 0).
    """
    where = f"notch {name!r}"
    center_hz = positive(where, "center_hz", center_hz)
    depth_db = positive(where, "depth_db", depth_db)
    zp = positive(where, "width_hz", width_hz) / (2.0 * center_hz)
    zz = zp * 10.0 ** (-depth_db / 20.0)
    w0 = 2.0 * math.pi * center_hz
    # H = 1 - 2 (zp - zz) w0 s / den; both states scaled by w0 so they share the input's unit.
    matrices = ([[0.0, w0], [-w0, -2.0 * zp * w0]], [0.0, w0], [0.0, -2.0 * (zp - zz)], 1.0)
    return siso(name, (input, output), matrices, ["lowpass", "bandpass"])


def notch_discrete(
    name: str,
    *,
    input: str,
    output: str,
    center_hz: float,
    depth_db: float,
    width_hz: float,
    dt_s: float,
) -> StateSpace:
    """The :func:`notch` by Tustin prewarped at ``center_hz``, sampled every ``dt_s`` s.

    Prewarping keeps the null at exactly ``center_hz`` (below the Nyquist frequency); plain
    Tustin moves it to ``(2/T) atan(w0 T / 2)``, an 11 Hz notch at 40 Hz to about 9.07 Hz.
    """
    where = f"notch_discrete {name!r}"
    nyquist_hz = 0.5 / positive(where, "dt_s", dt_s)
    if positive(where, "center_hz", center_hz) >= nyquist_hz:
        raise fail(where, "center_hz", f"below the Nyquist frequency {nyquist_hz} Hz", center_hz)
    shape = {"center_hz": center_hz, "depth_db": depth_db, "width_hz": width_hz}
    return tustin(notch(name, input=input, output=output, **shape), dt_s, prewarp_hz=center_hz)


def antialias(
    name: str,
    *,
    input: str,
    output: str,
    order: int,
    cutoff_hz: float,
    kind: FilterKind = "butterworth",
) -> StateSpace:
    """An all-pole low-pass anti-aliasing filter, unity DC gain, -3 dB at ``cutoff_hz``.

    From scipy's analog prototypes (``buttap``; ``besselap`` with ``norm="mag"``), realized
    in controllable canonical form at 1 rad/s and then scaled to the cutoff (``A -> wc A``,
    ``B -> wc B``), which keeps the entries of the order of ``wc`` rather than ``wc^order``.
    States ``<name>.x1`` .. ``<name>.x<order>``.

    Parameters
    ----------
    order
        Filter order (integer >= 1).
    cutoff_hz
        The -3 dB frequency, Hz (> 0).
    kind
        ``"butterworth"`` (maximally flat magnitude) or ``"bessel"`` (maximally flat delay).
    """
    where = f"antialias {name!r}"
    n = integer(where, "order", order, 1)
    wc = 2.0 * math.pi * positive(where, "cutoff_hz", cutoff_hz)
    poles = _PROTOTYPES[choice(where, "kind", kind, _PROTOTYPES)](n)
    den = np.real(np.poly(poles))  # monic; the poles come in conjugate pairs
    A = np.eye(n, k=-1)
    A[0, :] = -den[1:]
    B, C = np.zeros(n), np.zeros(n)
    B[0], C[-1] = wc, den[-1]  # numerator den(0): unity gain at DC
    return siso(name, (input, output), (wc * A, B, C, 0.0), [f"x{i}" for i in range(1, n + 1)])


def sensor(
    name: str,
    *,
    input: str,
    output: str,
    gain: float = 1.0,
    wn_radps: float | None = None,
    zeta: float | None = None,
    tau_s: float | None = None,
) -> StateSpace:
    """A sensor: ``gain`` times second-order, first-order or no dynamics.

    ``wn_radps`` with ``zeta`` give ``gain wn^2 / (s^2 + 2 zeta wn s + wn^2)`` (states
    ``position``, ``rate``); ``tau_s`` gives ``gain / (tau s + 1)`` (state ``output``);
    neither gives the static ``gain``. A bias is not linear: see :func:`biased_sensor`.

    Parameters
    ----------
    gain
        Output units per input unit.
    wn_radps, zeta
        Natural frequency, rad/s (> 0), and damping ratio (>= 0): both or neither.
    tau_s
        Time constant, s (> 0); not together with ``wn_radps``.
    """
    where = f"sensor {name!r}"
    k = finite(where, "gain", gain)
    if (wn_radps is None) != (zeta is None):
        raise fail(where, "wn_radps and zeta", "given together", (wn_radps, zeta))
    if wn_radps is not None and zeta is not None:
        if tau_s is not None:
            raise fail(where, "tau_s", "None when wn_radps is given", tau_s)
        return _second_order(where, name, (input, output), wn_radps, zeta, k)
    if tau_s is not None:
        tau_s = positive(where, "tau_s", tau_s)
        return first_order_lag(name, input=input, output=output, tau_s=tau_s, k=k)
    return siso(name, (input, output), ([], [], [], k), [])


@dataclass(frozen=True, eq=False)
class Block:
    """A linear block paired with what only its nonlinear realization uses.

    A perturbation model about a trim carries no constants, so a sensor bias drops out of
    :attr:`linear`; it is kept in :attr:`output_bias` (read-only; output name to the
    constant added to that output, in its unit) for the nonlinear realization.
    """

    linear: StateSpace
    output_bias: Mapping[str, float]

    def __post_init__(self) -> None:
        unknown = sorted(set(self.output_bias) - set(self.linear.outputs))
        if unknown:
            raise ModelError(
                f"Block: output_bias names unknown outputs {unknown}; "
                f"the outputs are {list(self.linear.outputs)}"
            )
        bias = {k: finite("Block", f"output_bias[{k!r}]", v) for k, v in self.output_bias.items()}
        object.__setattr__(self, "output_bias", MappingProxyType(bias))


def biased_sensor(
    name: str,
    *,
    input: str,
    output: str,
    bias: float,
    gain: float = 1.0,
    wn_radps: float | None = None,
    zeta: float | None = None,
    tau_s: float | None = None,
) -> Block:
    """A :func:`sensor` whose output carries a constant ``bias`` (output units).

    The bias drops out of the linear perturbation model ``.linear`` and is kept in
    ``.output_bias[output]`` for the nonlinear realization.
    """
    bias = finite(f"sensor {name!r}", "bias", bias)
    linear = sensor(
        name, input=input, output=output, gain=gain, wn_radps=wn_radps, zeta=zeta, tau_s=tau_s
    )
    return Block(linear=linear, output_bias={output: bias})


def _accumulator(
    where: str, name: str, io: tuple[str, str], dt_s: float, gains: tuple[float, float],
    method: str, ki_param: str,
) -> StateSpace:  # fmt: skip
    """``x[k+1] = x[k] + ki T u[k]``, ``y[k] = x[k] + (kp + c ki T) u[k]``, c by method."""
    dt_s = positive(where, "dt_s", dt_s)
    kp, ki = finite(where, "kp", gains[0]), finite(where, ki_param, gains[1])
    c = _FEEDTHROUGH[choice(where, "method", method, _FEEDTHROUGH)]
    matrices = ([[1.0]], [ki * dt_s], [1.0], kp + c * ki * dt_s)
    return siso(name, io, matrices, ["integral"], dt_s)


def integrator(
    name: str,
    *,
    input: str,
    output: str,
    dt_s: float,
    k: float = 1.0,
    method: IntegrationMethod = "forward",
) -> StateSpace:
    """A discrete integrator, ``k/s`` sampled every ``dt_s`` s (> 0) by ``method``.

    ``"forward"`` Euler ``kT/(z-1)`` has no feedthrough, which keeps the loops of the
    assembled model free of algebraic loops; ``"backward"`` is ``kT z/(z-1)``,
    ``"trapezoidal"`` ``(kT/2)(z+1)/(z-1)``. All share ``x[k+1] = x[k] + k T u[k]``; the
    state ``<name>.integral`` is in output units.
    """
    where = f"integrator {name!r}"
    return _accumulator(where, name, (input, output), dt_s, (0.0, k), method, "k")


def pi_controller(
    name: str,
    *,
    input: str,
    output: str,
    dt_s: float,
    kp: float,
    ki: float,
    method: IntegrationMethod = "forward",
) -> StateSpace:
    """A discrete PI controller ``kp + ki I(z)``, ``I(z)`` the :func:`integrator` by ``method``.

    Its feedthrough is ``kp + c ki T`` (c = 0, 1, 1/2 by method): never zero when ``kp != 0``.

    Parameters
    ----------
    dt_s
        Sample interval, s (> 0).
    kp, ki
        Proportional gain; integral gain, per second.
    """
    where = f"pi_controller {name!r}"
    return _accumulator(where, name, (input, output), dt_s, (kp, ki), method, "ki")


def unit_delay(name: str, *, input: str, output: str, dt_s: float, frames: int = 1) -> StateSpace:
    """A pure delay ``z^-frames`` every ``dt_s`` s: a shift register, no feedthrough.

    State ``<name>.frame<i>`` holds ``u[k-i]``, i = 1..frames; ``frames = 0`` is the identity
    (no states, ``D = 1``). A delay that is not a whole number of frames belongs to
    :func:`overplot.lti.discretize.zoh_with_input_delay`, which realizes it exactly.
    """
    where = f"unit_delay {name!r}"
    dt_s = positive(where, "dt_s", dt_s)
    n = integer(where, "frames", frames, 0)
    B, C = np.zeros(n), np.zeros(n)
    if n:
        B[0], C[-1] = 1.0, 1.0
    matrices = (np.eye(n, k=-1), B, C, 0.0 if n else 1.0)
    return siso(name, (input, output), matrices, [f"frame{i}" for i in range(1, n + 1)], dt_s)
