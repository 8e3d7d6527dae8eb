"""A sign and scale check of each surface against a model card's primary control derivative.

Each primary surface drives one rate: aileron the roll acceleration (L_da), elevator the
pitch acceleration (M_de), rudder the yaw acceleration (N_dr). Over the maneuvers of a
flight file, the rate's smoothed derivative (Savitzky-Golay) is regressed on the surface's
perturbation with the axis's states as further regressors, so the damping does not bias the
control term (equation error, Klein & Morelli, "Aircraft System Identification", ch. 5), and
one bias per maneuver takes its trim. The flight's control power is then compared with the
card's continuous derivative: the same sign and a ratio within ``AGREE_FACTOR`` agree; an
opposite sign is a map's sign (``scale = -1``); a ratio near 57.3 or 1/57.3 is a map's unit
(``from_unit = "rad"``); anything else is the model's control power, not the map.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.signal import savgol_filter

from overplot.aircraft.derivatives import derivative
from overplot.analysis.airframe import AXES as FORMS
from overplot.analysis.airframe import card_surface_model
from overplot.channels import SURFACES
from overplot.errors import ModelError
from overplot.lti.card import ModelCard

AGREE_FACTOR = 4.0
"""Flight / model control power within 1/4 .. 4 (and of the same sign) agrees."""
UNIT_FACTOR = math.degrees(1.0)
"""A ratio near this (57.3) or its inverse is a surface in radians labelled degrees (or the
other way round)."""
UNIT_BAND = 2.0
"""A ratio within this factor of ``UNIT_FACTOR`` (or its inverse) is taken as a unit error."""
DETERMINED_T = 5.0
"""A control power whose estimate is under this many standard errors from 0 is not
determined by the maneuvers (the surface did not move enough, whatever its unit): a surface
not excited is not judged."""
SMOOTH_S = 0.3
"""The Savitzky-Golay window, s (cubic): smooths the rate's noise, keeps a doublet's shape."""


@dataclass(frozen=True)
class SurfaceAxis:
    """A surface, the rate it drives, its primary control derivative, the regressors."""

    surface: str
    rate: str
    derivative: str
    motion: str  # what the surface does, for the line: "rolls"
    states: tuple[str, ...]  # further regressors (channels, converted to rad and rad/s)
    inputs: tuple[str, ...]  # other surfaces of the axis, deg


AXES: tuple[SurfaceAxis, ...] = (
    SurfaceAxis("aileron_deg", "p_dps", "L_da", "rolls",
                ("beta_deg", "p_dps", "r_dps"), ("rudder_deg",)),
    SurfaceAxis("elevator_deg", "q_dps", "M_de", "pitches", ("alpha_deg", "q_dps"), ()),
    SurfaceAxis("rudder_deg", "r_dps", "N_dr", "yaws",
                ("beta_deg", "p_dps", "r_dps"), ("aileron_deg",)),
)  # fmt: skip


@dataclass(frozen=True)
class ControlFit:
    """A control derivative estimated by equation error, with its standard error."""

    estimate: float
    sigma: float
    samples: int


def control_derivative(
    t_s: NDArray[np.float64],
    rate_radps: NDArray[np.float64],
    surface_deg: NDArray[np.float64],
    others: Mapping[str, NDArray[np.float64]],
    windows: Sequence[tuple[float, float]],
) -> ControlFit:
    """``d(rate)/d(surface)``, rad/s^2 per deg, by least squares over ``windows``.

    ``rate_dot = b * surface + sum(c_k * other_k) + bias_w`` with one bias per window (its
    trim); the rate's derivative is a cubic Savitzky-Golay fit over ``SMOOTH_S``. ``others``
    are the further regressors in their model units (rad, rad/s, deg for other surfaces).
    """
    rows: list[NDArray[np.float64]] = []
    targets: list[NDArray[np.float64]] = []
    for w, (start, end) in enumerate(windows):
        inside = (t_s >= start) & (t_s <= end)
        n = int(inside.sum())
        dt_s = float(np.median(np.diff(t_s[inside]))) if n > 1 else 0.0
        points = 2 * int(SMOOTH_S / dt_s / 2) + 1 if dt_s > 0 else 0
        if n < max(points, 7) or points < 5:
            continue
        rate_dot = savgol_filter(rate_radps[inside], points, 3, deriv=1, delta=dt_s)
        columns = [surface_deg[inside], *(x[inside] for x in others.values())]
        biases = np.zeros((n, len(windows)))
        biases[:, w] = 1.0
        rows.append(np.column_stack([*columns, biases]))
        targets.append(rate_dot)
    if not rows:
        raise ModelError("no maneuver long enough to regress the rate's derivative on")
    X, y = np.vstack(rows), np.concatenate(targets)
    X = X[:, np.any(X != 0, axis=0)]  # the biases of windows left out
    theta, *_ = np.linalg.lstsq(X, y, rcond=None)
    dof = max(1, X.shape[0] - X.shape[1])
    residual = y - X @ theta
    variance = float(residual @ residual) / dof
    cov = variance * np.linalg.pinv(X.T @ X)
    return ControlFit(float(theta[0]), math.sqrt(max(0.0, float(cov[0, 0]))), int(X.shape[0]))


@dataclass(frozen=True)
class SurfaceCheck:
    """The verdict on one surface: ``kind`` is ``agrees``, ``sign``, ``unit``, ``power`` or
    ``not_excited`` (or ``no_model``/``no_data``); ``line`` says it in words."""

    surface: str
    derivative: str
    kind: str
    line: str
    flight: float | None = None
    model: float | None = None
    peak_deg: float = 0.0

    @property
    def ratio(self) -> float | None:
        if self.flight is None or not self.model:
            return None
        return self.flight / self.model

    def to_dict(self) -> dict[str, object]:
        return {
            "surface": self.surface, "derivative": self.derivative, "verdict": self.kind,
            "line": self.line, "flight": self.flight, "model": self.model,
            "ratio": self.ratio, "peak_deg": self.peak_deg,
        }  # fmt: skip


_UNIT_FIXES = (
    (UNIT_FACTOR, 'from_unit = "rad" is missing'),
    (1 / UNIT_FACTOR, 'from_unit = "rad" is wrong: the values are degrees'),
)
"""Flight / model near 57.3: the surface is in rad, labelled deg; near 1/57.3: the reverse."""


def verdict(axis: SurfaceAxis, flight: float, model: float, peak_deg: float) -> SurfaceCheck:
    """What the flight's control power ``flight`` says against the model's ``model``."""
    s, d = axis.surface, axis.derivative
    ratio = flight / model
    size = abs(ratio)
    opposite = ratio < 0
    sign = "scale = -1" if opposite else ""
    for factor, fix in _UNIT_FIXES:
        if factor / UNIT_BAND <= size <= factor * UNIT_BAND:
            also = f", and {sign}" if opposite else ""
            line = f"{s}: the flight's {d} is {size:.3g} x the model's: {fix}{also}"
            return SurfaceCheck(s, d, "unit", line, flight, model, peak_deg)
    agrees = 1 / AGREE_FACTOR <= size <= AGREE_FACTOR
    if opposite:
        # A primary control's sign is the surface's physics (the right aileron trailing edge
        # down rolls left on every aircraft), so an opposite sign is the map's, whatever the
        # size: a model of another aircraft (a first guess) differs in size, not in sign.
        size_note = "" if agrees else f" (and {size:.3g} x the model's {d} in size)"
        line = f"{s}: the flight {axis.motion} the other way than the model: scale = -1{size_note}"
        return SurfaceCheck(s, d, "sign", line, flight, model, peak_deg)
    if agrees:
        line = f"{s}: agrees with the model's {d} (flight / model {ratio:.2f})"
        return SurfaceCheck(s, d, "agrees", line, flight, model, peak_deg)
    line = (
        f"{s}: the flight's control power is {ratio:.3g} x the model's {d} (the model, not the map)"
    )
    return SurfaceCheck(s, d, "power", line, flight, model, peak_deg)


def _model_units(name: str, values: NDArray[np.float64]) -> NDArray[np.float64]:
    """States in rad and rad/s (the model's), surfaces as they are, deg."""
    return values if name in SURFACES else np.radians(values)


def check_surfaces(
    t_s: NDArray[np.float64],
    channels: Mapping[str, NDArray[np.float64]],
    model_derivatives: Mapping[str, float],
    windows: Sequence[tuple[float, float]],
) -> list[SurfaceCheck]:
    """Each primary surface of ``channels`` checked against ``model_derivatives`` (L_da, M_de,
    N_dr by name, rad/s^2 per deg) over the maneuver ``windows``."""
    checks: list[SurfaceCheck] = []
    in_window = np.zeros(t_s.shape, dtype=bool)
    for start, end in windows:
        in_window |= (t_s >= start) & (t_s <= end)
    for axis in AXES:
        s, d = axis.surface, axis.derivative
        if s not in channels or axis.rate not in channels:
            continue
        model = model_derivatives.get(d)
        if model is None or model == 0:
            checks.append(SurfaceCheck(s, d, "no_model", f"{s}: the card has no {d}"))
            continue
        surface = channels[s]
        peak = _peak_departure(t_s, surface, windows)
        names = (*axis.states, *axis.inputs)
        others = {n: _model_units(n, channels[n]) for n in names if n in channels}
        fit = (
            control_derivative(t_s, np.radians(channels[axis.rate]), surface, others, windows)
            if peak > 0 and in_window.any()
            else None
        )
        if fit is None or abs(fit.estimate) < DETERMINED_T * fit.sigma:
            t = (
                f"; the estimate is {abs(fit.estimate) / fit.sigma:.2g} sigma"
                if fit and fit.sigma
                else ""
            )
            line = f"{s}: not excited (moved {peak:.2g} deg at most{t})"
            checks.append(SurfaceCheck(s, d, "not_excited", line, model=model, peak_deg=peak))
            continue
        checks.append(verdict(axis, fit.estimate, model, peak))
    return checks


def _peak_departure(
    t_s: NDArray[np.float64], surface: NDArray[np.float64], windows: Sequence[tuple[float, float]]
) -> float:
    """The surface's largest departure from its trim (each window's first value), deg."""
    peak = 0.0
    for start, end in windows:
        inside = surface[(t_s >= start) & (t_s <= end)]
        if inside.size:
            peak = max(peak, float(np.nanmax(np.abs(inside - inside[0]))))
    return peak


_CARD_FORMS = {"lateral": "lateral", "longitudinal": "short_period"}  # card axis -> form


def card_control_derivatives(cards: Mapping[str, ModelCard]) -> dict[str, float]:
    """The primary control derivatives (L_da, M_de, N_dr) of a test point's cards, from
    each card's continuous surface-driven model (``airframe.card_surface_model``)."""
    found: dict[str, float] = {}
    for axis_name, card in cards.items():
        form = FORMS.get(_CARD_FORMS.get(axis_name, ""))
        if card.drive == "surfaces":
            model = card_surface_model(card)
        elif form is not None:
            model = card_surface_model(
                card, states=form.states, inputs=form.inputs, outputs=form.outputs
            )
        else:
            continue
        for axis in AXES:
            if axis.surface in model.inputs:
                try:
                    found[axis.derivative] = derivative(model, axis.derivative)
                except ModelError:
                    continue  # the card's model has no such equation
    return found
