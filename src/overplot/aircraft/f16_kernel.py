"""The Stevens & Lewis F-16's equations, compiled by numba: the one implementation that
``overplot.aircraft.f16.F16`` evaluates (its docstrings give the references).

Why compiled: issue 3 asks for an RK4 step at 100 Hz within 3x of one JSBSim step, and the
display server flies this model at ten RK4 steps a 40 Hz frame in its nonlinear prediction.
In CPython one evaluation costs about 10 µs, spread over some 30 table lookups, the engine
and the arithmetic; no rearranging of scalar Python brings it near the target.

When it compiles: lazily, at the first call in a process, and cached on disk
(``overplot.aircraft.compiled``). Declaring signatures would compile
or load at every import, charging commands that never fly the F-16.

What it reads: only its arguments. numba freezes module globals into the compiled code, and
its cache is invalidated by an edit of this file alone, so a constant from the packaged JSON
or from another module would go stale silently. The tables, constants and configuration come
in as float arrays in the layouts below, packed once (``pack_tables``, ``F16``).

The lookups follow ``overplot.aircraft.tables`` exactly (its module docstring): the textbook
rule with its index arithmetic, extrapolation and ``THRUST`` variant, and its order of
operations, so that they agree with ``Table1D`` and ``Table2D`` to the last bits.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from overplot.aircraft.compiled import compiled
from overplot.aircraft.tables import Axis, F16Tables
from overplot.lti.statespace import FloatArray

# -- the layouts ---------------------------------------------------------------------------

# Rows of the axes array, and its columns: Axis's precomputed fields and its rule.
ALPHA, ELEVATOR, ABS_BETA, BETA, ALTITUDE, MACH = range(6)
PER_STEP, STEP, OFFSET, TOP, THRUST_RULE = range(5)
# Planes of the two-way aerodynamic tables (alpha first), of the one-way tables (CZ, then
# the damping derivatives in F16Tables.damp_names order) and of the thrust tables.
CX, CM, CL, CN, DLDA, DLDR, DNDA, DNDR = range(8)
CZ, DAMP = 0, 1
IDLE, MIL, MAX = range(3)

# The scalars vector: the aircraft's constants, one configuration (F16 fills both), then the
# ADC's constants (overplot.aircraft.atmosphere.ADC_CONSTANTS).
(
    S_FT2, B_FT, CBAR_FT, XCGR, G_FPS2, RTOD, DEG_PER_RAD,
    CY_BETA_PER_DEG, CY_AILERON, CY_RUDDER, AILERON_NORM_DEG, RUDDER_NORM_DEG,
    XCG, INV_MASS_PER_SLUG, EXACT_MASS, SENSOR_STATION_FT,
    TRANSONIC_ONSET_MACH, TRANSONIC_PER_MACH, TRANSONIC_DX_AC, TRANSONIC_DCMQ,
    CL_CANARD_PER_DEG, CM_CANARD_PER_DEG, CL_STRAKE_PER_DEG, CM_STRAKE_PER_DEG,
) = range(24)  # fmt: skip
C1_TO_HE = 24  # c1..c9 and he of the rounded moment equations: 10 slots
INERTIA = 34  # AXX, AYY, AZZ, AXZ, HX, XPQ, GAM, XQR, ZPQ, YPR of the exact ones: 10 slots
ADC = 44  # the ADC's constants, in ADC_NAMES order
ADC_NAMES = (
    "tfac_per_ft", "t0_degr", "t_cap_degr", "cap_alt_ft", "density_exponent", "gamma_r",
    "rho0_slugpft3",
)  # fmt: skip
TFAC_PER_FT, T0_DEGR, T_CAP_DEGR, CAP_ALT_FT, DENSITY_EXPONENT, GAMMA_R, RHO0 = range(7)
SCALARS = ADC + len(ADC_NAMES)


class KernelTables(NamedTuple):
    """The F-16's tables as arrays, in the order the kernel takes them."""

    axes: FloatArray  # (6, 5): ALPHA..MACH by PER_STEP..THRUST_RULE
    aero2d: FloatArray  # (8, alphas, widest second axis): CX..DNDR, NaN past a table's end
    aero1d: FloatArray  # (10, alphas): CZ, then the damping derivatives
    thrust: FloatArray  # (3, altitudes, Machs): IDLE, MIL, MAX


def _axis_row(axis: Axis) -> list[float]:
    per_step, step, offset, top = axis.lookup_numbers
    return [per_step, step, float(offset), float(top), float(axis.rule == "thrust")]


def pack_tables(tables: F16Tables) -> KernelTables:
    """The arrays of ``tables`` in the kernel's layouts (read-only)."""
    t = tables
    axes = [t.alpha, t.elevator, t.abs_beta, t.beta, t.altitude, t.mach]  # ALPHA..MACH
    two_way = [t.cx, t.cm, t.cl, t.cn, t.dlda, t.dldr, t.dnda, t.dndr]  # CX..DNDR
    width = max(len(table.second.breakpoints) for table in two_way)
    aero2d = np.full((len(two_way), len(t.alpha.breakpoints), width), np.nan)
    for plane, table in zip(aero2d, two_way, strict=True):
        values = table.as_array()
        plane[:, : values.shape[1]] = values
    aero1d = np.array([t.cz.values, *(d.values for d in t.damp)], dtype=np.float64)
    thrust = np.array([t.thrust_idle.values, t.thrust_mil.values, t.thrust_max.values])
    packed = KernelTables(np.array([_axis_row(a) for a in axes]), aero2d, aero1d, thrust)
    for array in packed:
        array.setflags(write=False)
    return packed


# -- the table lookup (tables.py's Axis.cell, Table1D.at, Table2D.at) -----------------------


@compiled
def cell(axes: FloatArray, axis: int, value: float) -> tuple[int, int, float]:
    """``Axis.cell``: the breakpoint index, its neighbour and ``|da|`` (0-based)."""
    per_step = axes[axis, PER_STEP]
    s = value * per_step if per_step != 0.0 else value / axes[axis, STEP]
    offset = axes[axis, OFFSET]
    thrust_rule = axes[axis, THRUST_RULE] != 0.0
    low = offset if thrust_rule else offset + 1.0
    high = axes[axis, TOP] - 1.0
    # trunc(s) clamped to [low, high]. Clamping first gives the same whole number (low and
    # high are whole) and keeps NaN and infinities inside the arrays (NaN takes low).
    if s >= high:
        k = high
    elif s > low:
        k = float(int(s))
    else:
        k = low
    index = int(k - offset)
    da = s - k
    if thrust_rule:
        return index, index + 1, da
    return (index, index + 1, abs(da)) if da >= 0.0 else (index, index - 1, abs(da))


@compiled
def _at1(values: FloatArray, located: tuple[int, int, float]) -> float:
    k, n, d = located
    return float(values[k] + d * (values[n] - values[k]))


@compiled
def _at2(
    values: FloatArray, first: tuple[int, int, float], second: tuple[int, int, float]
) -> float:
    # The textbook's order: along the first variable at both neighbours of the second.
    k, kk, da = first
    m, n, de = second
    t = values[k, m]
    u = values[k, n]
    v = t + da * (values[kk, m] - t)
    w = u + da * (values[kk, n] - u)
    return float(v + (w - v) * de)


@compiled
def lookup1(axes: FloatArray, axis: int, values: FloatArray, x: float) -> float:
    """One one-way table (a row of ``aero1d``) at ``x``: ``Table1D.__call__``."""
    return _at1(values, cell(axes, axis, x))


@compiled
def lookup2(
    axes: FloatArray, first: int, second: int, values: FloatArray, x: float, y: float
) -> float:
    """One two-way table (a plane of ``aero2d`` or ``thrust``) at ``(x, y)``:
    ``Table2D.__call__``."""
    return _at2(values, cell(axes, first, x), cell(axes, second, y))


# -- the engine and the air-data computer ---------------------------------------------------


@compiled
def tgear(throttle: float) -> float:
    """Commanded power level (percent) of a throttle setting (0-1): TGEAR, with its kink
    at 0.77 (military power, 50 %)."""
    return 64.94 * throttle if throttle <= 0.77 else 217.38 * throttle - 117.38


@compiled
def _rtau(dp: float) -> float:
    # Reciprocal time constant (1/s) of the power response to a power error dp (percent).
    if dp <= 25.0:
        return 1.0
    if dp >= 50.0:
        return 0.1
    return 1.9 - 0.036 * dp


@compiled
def power_rate(power_pct: float, commanded_pct: float) -> float:
    """Rate of the power state (percent/s): PDOT. Above 50 % (afterburner) the lag is 5/s;
    crossing 50 % the target is 60 % (from below) or 40 % (from above)."""
    if commanded_pct >= 50.0:
        if power_pct >= 50.0:
            return 5.0 * (commanded_pct - power_pct)
        target = 60.0
        return _rtau(target - power_pct) * (target - power_pct)
    if power_pct >= 50.0:
        return 5.0 * (40.0 - power_pct)
    return _rtau(commanded_pct - power_pct) * (commanded_pct - power_pct)


@compiled
def thrust_lbf(
    power_pct: float, alt_ft: float, mach: float, axes: FloatArray, thrust: FloatArray
) -> float:
    """Installed thrust (lbf): THRUST, idle-military below 50 % power, military-maximum
    above, each bilinear in altitude and Mach (linearly extrapolated outside)."""
    ca = cell(axes, ALTITUDE, alt_ft)
    cm = cell(axes, MACH, mach)
    t_mil = _at2(thrust[MIL], ca, cm)
    if power_pct < 50.0:
        t_idle = _at2(thrust[IDLE], ca, cm)
        return t_idle + (t_mil - t_idle) * power_pct * 0.02
    t_max = _at2(thrust[MAX], ca, cm)
    return t_mil + (t_max - t_mil) * (power_pct - 50.0) * 0.02


@compiled
def adc_mach_qbar(vt_fps: float, alt_ft: float, adc: FloatArray) -> tuple[float, float]:
    """Mach number and dynamic pressure (lbf/ft²) of the model's air-data computer, with its
    constants ``adc`` in ``ADC_NAMES`` order (``overplot.aircraft.atmosphere.adc``)."""
    tfac = 1.0 - adc[TFAC_PER_FT] * alt_ft
    temperature = adc[T_CAP_DEGR] if alt_ft >= adc[CAP_ALT_FT] else adc[T0_DEGR] * tfac
    rho = adc[RHO0] * tfac ** adc[DENSITY_EXPONENT]
    return vt_fps / math.sqrt(adc[GAMMA_R] * temperature), 0.5 * rho * vt_fps * vt_fps


# -- the equations (the textbook's subroutine F) --------------------------------------------


@compiled
def _coefficients(
    alpha: float,
    beta: float,
    u: FloatArray,
    scalars: FloatArray,
    axes: FloatArray,
    aero2d: FloatArray,
    aero1d: FloatArray,
) -> tuple[float, float, float, float, float, float]:
    # The table build-up of cx, cy, cz, cl, cm, cn (degrees in), before damping.
    el, ail, rdr = u[1], u[2], u[3]
    # Locate alpha, beta and elevator once; every table shares the cells.
    ca = cell(axes, ALPHA, alpha)
    ce = cell(axes, ELEVATOR, el)
    cb = cell(axes, BETA, beta)
    cab = cell(axes, ABS_BETA, abs(beta))
    sign_beta = 1.0 if beta >= 0.0 else -1.0
    dail = ail / scalars[AILERON_NORM_DEG]
    drdr = rdr / scalars[RUDDER_NORM_DEG]
    cxt = _at2(aero2d[CX], ca, ce)
    cyt = scalars[CY_BETA_PER_DEG] * beta + scalars[CY_AILERON] * dail
    cyt += scalars[CY_RUDDER] * drdr
    czt = _at1(aero1d[CZ], ca) * (1.0 - (beta / 57.3) ** 2) - 0.19 * (el / 25.0)
    clt = _at2(aero2d[CL], ca, cab) * sign_beta + _at2(aero2d[DLDA], ca, cb) * dail
    clt += _at2(aero2d[DLDR], ca, cb) * drdr
    cmt = _at2(aero2d[CM], ca, ce)
    cnt = _at2(aero2d[CN], ca, cab) * sign_beta + _at2(aero2d[DNDA], ca, cb) * dail
    cnt += _at2(aero2d[DNDR], ca, cb) * drdr
    if u.shape[0] > 4:  # an X-29-like's canard u[4] and strake flap u[5]: lift and moment
        czt -= scalars[CL_CANARD_PER_DEG] * u[4] + scalars[CL_STRAKE_PER_DEG] * u[5]
        cmt += scalars[CM_CANARD_PER_DEG] * u[4] + scalars[CM_STRAKE_PER_DEG] * u[5]
    return cxt, cyt, czt, clt, cmt, cnt


@compiled
def _evaluate(
    x: FloatArray,
    u: FloatArray,
    scalars: FloatArray,
    axes: FloatArray,
    aero2d: FloatArray,
    aero1d: FloatArray,
    thrust_tables: FloatArray,
    xd: FloatArray,
) -> tuple[float, float, float, float]:
    # Writes xdot into xd; returns the body-axis aerodynamic accelerations ay, az (ft/s²),
    # Mach and qbar.
    vt, alpha_r, beta_r, phi, theta, psi = x[0], x[1], x[2], x[3], x[4], x[5]
    p, q, r, alt, power = x[6], x[7], x[8], x[11], x[12]
    rtod = scalars[RTOD]
    alpha = alpha_r * rtod  # the tables take degrees
    beta = beta_r * rtod

    mach, qbar = adc_mach_qbar(vt, alt, scalars[ADC:])
    pow_dot = power_rate(power, tgear(u[0]))
    thrust = thrust_lbf(power, alt, mach, axes, thrust_tables)
    cxt, cyt, czt, clt, cmt, cnt = _coefficients(alpha, beta, u, scalars, axes, aero2d, aero1d)

    # Damping, and the moment transfer from the reference CG 0.35 to xcg.
    damp = aero1d[DAMP:]
    ca = cell(axes, ALPHA, alpha)
    cxq, cyr, cyp, czq = _at1(damp[0], ca), _at1(damp[1], ca), _at1(damp[2], ca), _at1(damp[3], ca)
    clr, clp, cmq = _at1(damp[4], ca), _at1(damp[5], ca), _at1(damp[6], ca)
    cnr, cnp = _at1(damp[7], ca), _at1(damp[8], ca)
    b, cbar, dxcg = scalars[B_FT], scalars[CBAR_FT], scalars[XCGR] - scalars[XCG]
    # The simulator's transonic truth (aircraft/transonic.py; zeros leave the textbook's):
    # the pitch aerodynamic centre aft and Cmq shifted, each by s**2 past the onset Mach.
    s = max(mach - scalars[TRANSONIC_ONSET_MACH], 0.0) * scalars[TRANSONIC_PER_MACH]
    cmq += scalars[TRANSONIC_DCMQ] * s * s
    tvt = 0.5 / vt
    b2v = b * tvt
    cq = cbar * q * tvt
    cxt += cq * cxq
    cyt += b2v * (cyr * r + cyp * p)
    czt += cq * czq
    clt += b2v * (clr * r + clp * p)
    cmt += cq * cmq + czt * (dxcg + scalars[TRANSONIC_DX_AC] * s * s)
    cnt += b2v * (cnr * r + cnp * p) - cyt * dxcg * cbar / b

    # Force equations in body axes, then (vt, alpha, beta).
    cbta = math.cos(beta_r)
    ub = vt * math.cos(alpha_r) * cbta
    vb = vt * math.sin(beta_r)
    wb = vt * math.sin(alpha_r) * cbta
    sth, cth = math.sin(theta), math.cos(theta)
    sph, cph = math.sin(phi), math.cos(phi)
    spsi, cpsi = math.sin(psi), math.cos(psi)
    qs = qbar * scalars[S_FT2]
    qsb = qs * b
    rm = scalars[INV_MASS_PER_SLUG]
    g = scalars[G_FPS2]
    ay = rm * qs * cyt
    az = rm * qs * czt
    udot = r * vb - q * wb - g * sth + rm * (qs * cxt + thrust)
    vdot = p * wb - r * ub + g * cth * sph + ay
    wdot = q * ub - p * vb + g * cth * cph + az
    dum = ub * ub + wb * wb
    xd[0] = vt_dot = (ub * udot + vb * vdot + wb * wdot) / vt
    xd[1] = (ub * wdot - wb * udot) / dum
    xd[2] = (vt * vdot - vb * vt_dot) * cbta / dum

    # Kinematics (Euler angles).
    qsph = q * sph
    xd[3] = p + (sth / cth) * (qsph + r * cph)
    xd[4] = q * cph - r * sph
    xd[5] = (qsph + r * cph) / cth

    # Moments.
    if scalars[EXACT_MASS] == 0.0:
        c1, c2, c3, c4, c5, c6, c7, c8, c9, he = scalars[C1_TO_HE:INERTIA]
        xd[6] = (c2 * p + c1 * r + c4 * he) * q + qsb * (c3 * clt + c4 * cnt)
        xd[7] = (c5 * p - c7 * he) * r + c6 * (r * r - p * p) + qs * cbar * c7 * cmt
        xd[8] = (c8 * p - c2 * r + c9 * he) * q + qsb * (c4 * clt + c9 * cnt)
    else:
        axx, ayy, azz, axz, hx, xpq, gam, xqr, zpq, ypr = scalars[INERTIA:ADC]
        roll, pitch, yaw = qsb * clt, qs * cbar * cmt, qsb * cnt
        xd[6] = (xpq * p * q - xqr * q * r + azz * roll + axz * (yaw + q * hx)) / gam
        xd[7] = (ypr * p * r - axz * (p * p - r * r) + pitch - r * hx) / ayy
        xd[8] = (zpq * p * q - xpq * q * r + axz * roll + axx * (yaw + q * hx)) / gam

    # Navigation: north, east and altitude rates.
    t1 = sph * cpsi
    t2 = cph * sth
    t3 = sph * spsi
    s3 = t1 * sth - cph * spsi
    s4 = t3 * sth + cph * cpsi
    s6 = t2 * cpsi + t3
    s7 = t2 * spsi - t1
    xd[9] = ub * cth * cpsi + vb * s3 + wb * s6
    xd[10] = ub * cth * spsi + vb * s4 + wb * s7
    xd[11] = ub * sth - vb * sph * cth - wb * cph * cth
    xd[12] = pow_dot
    return ay, az, mach, qbar


@compiled
def derivatives(
    x: FloatArray,
    u: FloatArray,
    scalars: FloatArray,
    axes: FloatArray,
    aero2d: FloatArray,
    aero1d: FloatArray,
    thrust: FloatArray,
) -> FloatArray:
    """The state derivative of ``F16.derivatives`` (13 states, 4 or 6 controls, unchecked); the
    tables are ``KernelTables``'s, passed one by one (a named tuple costs more to pass)."""
    xd = np.empty(13)
    _evaluate(x, u, scalars, axes, aero2d, aero1d, thrust, xd)
    return xd


@compiled
def outputs(
    x: FloatArray,
    u: FloatArray,
    scalars: FloatArray,
    axes: FloatArray,
    aero2d: FloatArray,
    aero1d: FloatArray,
    thrust: FloatArray,
) -> FloatArray:
    """The output channels of ``F16.outputs``, in its ``output_names`` order (unchecked)."""
    xd = np.empty(13)
    ay, az, mach, qbar = _evaluate(x, u, scalars, axes, aero2d, aero1d, thrust, xd)
    g, xa, to_deg = scalars[G_FPS2], scalars[SENSOR_STATION_FT], scalars[DEG_PER_RAD]
    y = np.empty(15)
    # alpha, beta, p, q, r, theta, phi in degrees, then the accelerations and air data
    for slot, state in enumerate((1, 2, 6, 7, 8, 4, 3)):
        y[slot] = x[state] * to_deg
    y[7] = -az / g
    y[8] = ay / g
    y[9] = -(az - xa * xd[7]) / g
    y[10] = (ay + xa * xd[8]) / g
    y[11], y[12], y[13], y[14] = x[0], mach, x[11], qbar
    return y
