"""The flight-control hardware in continuous time, as the simulator integrates it: the
actuators with their rate and position limits. Their linear part is the very block of
``fcs.laws``; the limits are what the linear model leaves out (the paper's rate saturation at
the rap). The sensors are the linear blocks of ``fcs.laws.sensor_suite`` as they are.

The arithmetic is in two numba-compiled scalar functions (``rates``, ``clamped``), which the
Python closed loop calls through ``actuator_derivative`` and ``clamp_actuator`` and the
compiled one (``fcs.compiled_loop``) calls directly: one implementation of the limits.
"""

from __future__ import annotations

from overplot.aircraft.compiled import compiled
from overplot.fcs.description import Actuator


@compiled
def rates(
    wn: float, zeta: float, limit: float, low: float, high: float,
    position_deg: float, rate_dps: float, command_deg: float,
) -> tuple[float, float]:  # fmt: skip
    """``actuator_derivative`` in plain numbers (``Actuator``'s fields in order)."""
    rate_dot = wn * wn * (command_deg - position_deg) - 2.0 * zeta * wn * rate_dps
    if abs(rate_dps) >= limit and rate_dot * rate_dps > 0.0:
        rate_dot = 0.0
    position_dot = max(-limit, min(limit, rate_dps))
    if (position_deg >= high and position_dot > 0.0) or (
        position_deg <= low and position_dot < 0.0
    ):
        position_dot = 0.0
    return position_dot, rate_dot


@compiled
def clamped(
    limit: float, low: float, high: float, position_deg: float, rate_dps: float
) -> tuple[float, float]:
    """``clamp_actuator`` in plain numbers."""
    rate = max(-limit, min(limit, rate_dps))
    position = max(low, min(high, position_deg))
    if (position >= high and rate > 0.0) or (position <= low and rate < 0.0):
        rate = 0.0
    return position, rate


def actuator_derivative(
    actuator: Actuator, position_deg: float, rate_dps: float, command_deg: float
) -> tuple[float, float]:
    """``(d position/dt, d rate/dt)`` of a rate- and position-limited second-order actuator.

    ``rate' = wn^2 (command - position) - 2 zeta wn rate``; the rate is held at
    ``±rate_limit_dps`` while the dynamics push it further out, and the position stops at its
    limits while the rate pushes it further out.
    """
    a = actuator
    return rates(
        a.wn_radps, a.zeta, a.rate_limit_dps, a.min_deg, a.max_deg,
        position_deg, rate_dps, command_deg,
    )  # fmt: skip


def clamp_actuator(actuator: Actuator, position_deg: float, rate_dps: float) -> tuple[float, float]:
    """The state kept inside its limits after an integration step, which may overshoot them;
    at a stop the surface stands still."""
    a = actuator
    return clamped(a.rate_limit_dps, a.min_deg, a.max_deg, position_deg, rate_dps)


def limits_reached(actuator: Actuator, position_deg: float, rate_dps: float) -> tuple[bool, bool]:
    """``(on the rate limit, on a position limit)``, for the simulator's record of the truth."""
    on_rate = abs(rate_dps) >= actuator.rate_limit_dps * (1.0 - 1e-9)
    on_stop = position_deg >= actuator.max_deg or position_deg <= actuator.min_deg
    return on_rate, on_stop


def actuator_numbers(actuator: Actuator) -> tuple[float, float, float, float, float]:
    """The fields ``rates`` takes, in its order (the compiled loop's actuator table row)."""
    a = actuator
    return (a.wn_radps, a.zeta, a.rate_limit_dps, a.min_deg, a.max_deg)
