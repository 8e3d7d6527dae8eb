"""Any aircraft shipped with JSBSim, behind overplot's ``AircraftModel`` interface.

JSBSim (the ``jsbsim`` wheel) is an independent 6-DOF flight dynamics model; ``JSBSimAircraft``
offers its aircraft with the states, controls and channels of overplot's own F-16, so that
trims, linear models and simulations can be cross-checked against a second implementation.

An evaluation writes the state into JSBSim's initial conditions (``ic/...``) and the surface
deflections straight into the properties that the aerodynamic model reads, made read-only so
that the flight-control system, which still runs for everything else, cannot overwrite them
(the "FCS bypass"). All models then run with the time step at zero, in JSBSim's trim mode
(actuators and filters at their steady state) and with the engines at their steady state: the
result depends on ``(x, u)`` alone, up to a few parts in 1e15 of round-off. Engine dynamics are
not a state. Sign conventions, property names and the aircraft tried: ``docs/jsbsim.md``.
Not thread-safe: one ``JSBSimAircraft`` per thread.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import jsbsim
import numpy as np

from overplot.aircraft.model import FlightCondition, FloatArray, TrimPoint
from overplot.errors import AircraftError, TrimError
from overplot.lti.statespace import StateSpace

STATE_NAMES = (
    "vt_fps", "alpha_rad", "beta_rad", "phi_rad", "theta_rad", "psi_rad",
    "p_radps", "q_radps", "r_radps", "pn_ft", "pe_ft", "alt_ft",
)  # fmt: skip
CONTROL_NAMES = ("throttle", "elevator_deg", "aileron_deg", "rudder_deg")
OUTPUT_NAMES = (
    "alpha_deg", "beta_deg", "p_dps", "q_dps", "r_dps", "theta_deg", "phi_deg",
    "nz_g", "ny_g", "vt_fps", "mach", "alt_ft", "qbar_psf",
)  # fmt: skip

_DEG = 180.0 / math.pi
# The output channels: JSBSim property and the factor to the channel's unit, in OUTPUT_NAMES
# order. p, q, r are relative to the Earth, like the states (no wind, so also to the air).
_OUTPUT_PROPERTIES = (
    ("aero/alpha-deg", 1.0), ("aero/beta-deg", 1.0), ("velocities/p-rad_sec", _DEG),
    ("velocities/q-rad_sec", _DEG), ("velocities/r-rad_sec", _DEG),
    ("attitude/theta-deg", 1.0), ("attitude/phi-deg", 1.0), ("accelerations/Nz", 1.0),
    ("accelerations/Ny", 1.0), ("velocities/vt-fps", 1.0), ("velocities/mach", 1.0),
    ("position/h-sl-ft", 1.0), ("aero/qbar-psf", 1.0),
)  # fmt: skip
# The derivatives JSBSim gives as they are, for STATE_NAMES[3:] (phi_rad on).
_RATE_PROPERTIES = (
    "velocities/phidot-rad_sec", "velocities/thetadot-rad_sec", "velocities/psidot-rad_sec",
    "accelerations/pdot-rad_sec2", "accelerations/qdot-rad_sec2", "accelerations/rdot-rad_sec2",
    "velocities/v-north-fps", "velocities/v-east-fps", "velocities/h-dot-fps",
)  # fmt: skip
_BODY_ACCELERATIONS = tuple(f"accelerations/{c}dot-ft_sec2" for c in "uvw")

# The aircraft flies over a fixed point, 45 deg N 0 deg E, whatever pn_ft and pe_ft say:
# JSBSim's forces do not depend on a test point's few miles (gravity and the atmosphere vary
# over hundreds), and a fixed point keeps every call at the same gravity and Earth rotation.
_REFERENCE_LATITUDE_RAD = math.radians(45.0)
# The ground is put far below the lowest test point: overplot predicts free flight, and
# JSBSim would otherwise add gear contact forces and ground effect near sea level.
_TERRAIN_ELEVATION_FT = -10_000.0
_MIN_VT_FPS = 1.0  # alpha and beta are undefined at rest
# Passes of all models between resetting the engines and their steady state: a system that
# reads another's output sees it one pass late (the c172x's automatic mixture needs two).
_SETTLING_PASSES = 3
# At most this many passes to close the alpha-dot loop (see _evaluate); the c172x needs seven
# from a trim perturbed by 3 deg of alpha, models without alpha-dot terms two.
_MAX_LOOP_PASSES = 20

# A JSBSim trim whose derivatives, re-evaluated through the FCS bypass, exceed this norm
# (states' units per second) is refused. JSBSim's own tolerances are 1e-3 ft/s^2 on udot and
# wdot and 1e-4 rad/s^2 on pdot, qdot, rdot; the trims tried come out below 1e-3.
TRIM_RESIDUAL_TOLERANCE = 1e-2
_TRIMMED = [i for i, n in enumerate(STATE_NAMES) if n not in ("pn_ft", "pe_ft")]

# Central-difference steps, one per variable in its own unit: small enough to stay inside a
# cell of JSBSim's aerodynamic tables (alpha breakpoints are degrees apart, Mach 0.1 apart),
# large enough to stay clear of the engine steady-state tolerance (1e-4 lbf of thrust).
_STEPS = {
    "vt_fps": 0.1, "alpha_rad": 1e-4, "beta_rad": 1e-4, "phi_rad": 1e-4, "theta_rad": 1e-4,
    "psi_rad": 1e-4, "p_radps": 1e-4, "q_radps": 1e-4, "r_radps": 1e-4, "pn_ft": 10.0,
    "pe_ft": 10.0, "alt_ft": 10.0,
    "throttle": 1e-3, "elevator_deg": 0.01, "aileron_deg": 0.01, "rudder_deg": 0.01,
}  # fmt: skip


class UnknownAircraftError(AircraftError, KeyError):
    """No aircraft of that name ships with JSBSim. Catchable as KeyError or ValueError."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


@dataclass(frozen=True)
class SurfaceLink:
    """A JSBSim property that a control drives: ``value_rad = gain * radians(deflection)``."""

    prop: str
    gain: float


class _SilentLogger(jsbsim.FGLogger):
    """Drops every JSBSim log record (file errors, trim reports, mass-balance reports)."""

    def set_level(self, level: jsbsim.LogLevel) -> None: ...
    def file_location(self, filename: str, line: int) -> None: ...
    def message(self, message: str) -> None: ...
    def format(self, format: jsbsim.LogFormat) -> None: ...
    def flush(self) -> None: ...


_SILENT_LOGGER = _SilentLogger()
# A handle on the process-wide debug level (a static member). jsbsim 1.3.3 ships stubs, but
# FGJSBBase.__init__ lacks its "-> None" there and its debug_lvl getter claims to return None.
_JSBBASE = jsbsim.FGJSBBase()  # type: ignore[no-untyped-call]


@contextmanager
def _quiet() -> Iterator[None]:
    """Silence JSBSim for the duration, then restore the caller's logger and debug level.

    With the process-wide ``debug_lvl`` above zero the FGFDMExec constructor prints a banner
    and run_ic a mass report; the rest goes to a per-thread logger. Both are swapped here, not
    set once, to leave other JSBSim users alone.
    """
    previous_level: int = _JSBBASE.debug_lvl  # type: ignore[assignment]
    previous_logger = jsbsim.get_logger()
    _JSBBASE.debug_lvl = 0
    jsbsim.set_logger(_SILENT_LOGGER)
    try:
        yield
    finally:
        jsbsim.set_logger(previous_logger)
        _JSBBASE.debug_lvl = previous_level


def available_aircraft() -> tuple[str, ...]:
    """The names of the aircraft shipped inside the ``jsbsim`` package, sorted."""
    root = Path(jsbsim.get_default_root_dir()) / "aircraft"
    return tuple(sorted(d.name for d in root.iterdir() if (d / f"{d.name}.xml").is_file()))


def _surface_links(fdm: jsbsim.FGFDMExec) -> dict[str, tuple[SurfaceLink, ...]]:
    """The properties each surface control drives: JSBSim's standard surface properties.

    The aileron pair is antisymmetric (right = -left, each positive trailing edge down), so a
    deflection is the c172x's ``fcs/effective-aileron-pos`` = (left - right) / 2; an aircraft
    that defines its own ``fcs/aileron-pos-rad`` (the f16) reads that instead.
    """
    if fdm.get_property_manager().hasNode("fcs/aileron-pos-rad"):
        aileron: tuple[SurfaceLink, ...] = (SurfaceLink("fcs/aileron-pos-rad", 1.0),)
    else:
        aileron = (SurfaceLink("fcs/left-aileron-pos-rad", 1.0),
                   SurfaceLink("fcs/right-aileron-pos-rad", -1.0))  # fmt: skip
    return {
        "elevator_deg": (SurfaceLink("fcs/elevator-pos-rad", 1.0),),
        "aileron_deg": aileron,
        "rudder_deg": (SurfaceLink("fcs/rudder-pos-rad", 1.0),),
    }


def _new_fdm(aircraft: str) -> jsbsim.FGFDMExec:
    """An FGFDMExec with ``aircraft`` loaded, engines running, gear up, output off (quiet)."""
    fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
    try:
        if not fdm.load_model(aircraft):
            raise AircraftError(
                f"JSBSim cannot load the aircraft {aircraft!r} (blank or malformed)"
            )
        fdm.disable_output()  # some aircraft declare CSV files and sockets as outputs
        fdm["ic/terrain-elevation-ft"] = _TERRAIN_ELEVATION_FT
        fdm["ic/lat-geod-rad"] = _REFERENCE_LATITUDE_RAD
        fdm["ic/long-gc-rad"] = 0.0
        fdm["gear/gear-cmd-norm"] = 0.0
        fdm["propulsion/set-running"] = -1  # -1: every engine
        fdm.run_ic()  # a first pass finds the properties that only FlightGear provides
    except jsbsim.BaseError as error:  # dr1, f104, L17, fokker50 read FlightGear properties
        message = str(error).strip()
        raise AircraftError(
            f"JSBSim cannot fly the aircraft {aircraft!r} alone: {message}"
        ) from None
    return fdm


class JSBSimAircraft:
    """A JSBSim aircraft with the standard overplot states, controls and output channels.

    Parameters
    ----------
    name
        An aircraft directory inside the ``jsbsim`` package (``"f16"``, ``"c172x"``, ...),
        with or without the ``"jsbsim:"`` prefix of the command line and test-point cards.

    Raises
    ------
    UnknownAircraftError
        No such aircraft ships with JSBSim (a ``KeyError`` and a ``ValueError``).
    ValueError
        JSBSim cannot fly the aircraft outside FlightGear, or its elevator, aileron or rudder
        moves no aerodynamic moment through the standard surface properties.

    Notes
    -----
    No engine state. ``p_radps``... are body rates relative to the Earth; ``pn_ft`` and
    ``pe_ft`` do not move the aircraft (see ``_REFERENCE_LATITUDE_RAD``). ``throttle`` is the
    pilot's lever, 0 to 1, on every engine (``fcs/throttle-cmd-norm[i]``, through the
    aircraft's own mapping: on the f16 0.5 is military power, 1 full afterburner); the
    surfaces are the deflections the aerodynamics read (``surface_links``), in degrees.
    """

    def __init__(self, name: str) -> None:
        aircraft = name.removeprefix("jsbsim:")
        known = available_aircraft()
        if aircraft not in known:
            raise UnknownAircraftError(
                f"JSBSim ships no aircraft named {aircraft!r}; {len(known)} are available, "
                f"for example {', '.join(known[:8])}"
            )
        self._aircraft = aircraft
        with _quiet():
            self._fdm = _new_fdm(aircraft)
        pm = self._fdm.get_property_manager()

        def node(path: str) -> jsbsim.FGPropertyNode:
            found = pm.get_node(path)
            if found is None:
                raise RuntimeError(f"JSBSim aircraft {aircraft!r} has no property {path!r}")
            return found

        self._ic = {
            key: node(f"ic/{key}")
            for key in ("h-sl-ft", "phi-rad", "theta-rad", "psi-true-rad", "vn-fps", "ve-fps",
                        "vd-fps", "u-fps", "v-fps", "w-fps", "p-rad_sec", "q-rad_sec",
                        "r-rad_sec")
        }  # fmt: skip
        self._winds = tuple(node(f"atmosphere/wind-{d}-fps") for d in ("north", "east", "down"))
        self._uvw = tuple(node(f"velocities/{c}-fps") for c in "uvw")
        self._uvw_dot = tuple(node(p) for p in _BODY_ACCELERATIONS)
        self._rates = tuple(node(p) for p in _RATE_PROPERTIES)
        self._loop = self._uvw_dot + self._rates[3:6]  # body accelerations: u, v, w, p, q, r
        self._outputs = tuple((node(p), factor) for p, factor in _OUTPUT_PROPERTIES)
        n_engines = self._fdm.get_propulsion().get_num_engines()
        self._throttles = tuple(node(f"fcs/throttle-cmd-norm[{i}]") for i in range(n_engines))
        self._links = _surface_links(self._fdm)
        self._surfaces = {
            control: tuple((node(link.prop), link.gain) for link in links)
            for control, links in self._links.items()
        }
        for driven in self._surfaces.values():
            for surface, _ in driven:
                surface.set_attribute(jsbsim.Attribute.WRITE, False)  # the FCS bypass
        self._check_surfaces()

    # -- the AircraftModel interface ---------------------------------------------------------
    @property
    def name(self) -> str:
        """``jsbsim:NAME``, the aircraft's name on the command line and in test-point cards."""
        return f"jsbsim:{self._aircraft}"

    @property
    def state_names(self) -> tuple[str, ...]:
        return STATE_NAMES

    @property
    def control_names(self) -> tuple[str, ...]:
        return CONTROL_NAMES

    @property
    def output_names(self) -> tuple[str, ...]:
        return OUTPUT_NAMES

    @property
    def surface_links(self) -> dict[str, tuple[SurfaceLink, ...]]:
        """For each surface control, the JSBSim properties it drives."""
        return dict(self._links)

    def derivatives(self, x: FloatArray, u: FloatArray) -> FloatArray:
        """The state derivative at ``(x, u)``, in the states' units per second.

        ``d(vt, alpha, beta)/dt`` from JSBSim's body accelerations (``accelerations/udot-ft_sec2``
        ...), the others as JSBSim gives them (``_RATE_PROPERTIES``). Its Euler-angle rates
        leave out the local frame's transport rate (v / R: 3e-5 rad/s at 600 ft/s).
        """
        self._evaluate(x, u)
        return self._read_derivatives()

    def outputs(self, x: FloatArray, u: FloatArray) -> FloatArray:
        """The standard output channels at ``(x, u)``.

        ``nz_g``, ``ny_g``: JSBSim's load factors at the centre of gravity (``accelerations/Nz``,
        ``Ny``), the specific force along body -z and +y over standard gravity: +1 in level
        flight (0.998 at 45 deg N, the Earth's rotation lightening the aircraft) and negative
        for a positive sideslip on a stable airframe.
        """
        self._evaluate(x, u)
        return self._read_outputs()

    # -- trim and linearization ----------------------------------------------------------------
    def trim(self, condition: FlightCondition) -> TrimPoint:
        """Straight-and-level trim by JSBSim's own trim (FGTrim, mode tFull).

        JSBSim trims with the aircraft's flight-control system in the loop, moving the pilot's
        commands (pitch trim, aileron, rudder, throttle) and solving for alpha, beta and bank
        at gamma = 0. The surface deflections it arrives at are then re-evaluated through the
        FCS bypass, and the trim is accepted only if those derivatives stay within
        ``TRIM_RESIDUAL_TOLERANCE``. Every trim uses a fresh JSBSim instance.

        Raises
        ------
        TrimError
            JSBSim's trim failed, or its result does not hold through the bypass; the message
            gives the condition and the residual.
        NotImplementedError
            A turn or a pull-up was asked for.
        ValueError
            ``weight_lb`` or ``xcg`` was given: the adapter flies the aircraft's own mass
            properties, which the message reports.
        """
        if condition.kind != "level":
            raise AircraftError(
                f"{self.name}: the JSBSim adapter trims straight and level only, "
                f"not a {condition.kind}"
            )
        with _quiet():
            fdm = _new_fdm(self._aircraft)
            mass = (
                f"weight {fdm['inertia/weight-lbs']:.0f} lb, cg x {fdm['inertia/cg-x-in']:.1f} in"
            )
            if condition.weight_lb is not None or condition.xcg is not None:
                raise AircraftError(
                    f"{self.name} flies its own mass properties ({mass}); weight_lb="
                    f"{condition.weight_lb} and xcg={condition.xcg} cannot be set"
                )
            fdm["ic/h-sl-ft"] = condition.alt_ft  # before the speed, which Mach depends on
            if condition.mach is not None:
                fdm["ic/mach"] = condition.mach
            elif condition.vt_fps is not None:
                fdm["ic/vt-fps"] = condition.vt_fps
            for key in ("gamma-rad", "beta-rad", "phi-rad", "psi-true-rad", "p-rad_sec",
                        "q-rad_sec", "r-rad_sec"):  # fmt: skip
                fdm[f"ic/{key}"] = 0.0
            fdm["fcs/throttle-cmd-norm"] = 0.5  # where JSBSim's throttle search starts
            failure = ""
            try:
                if not fdm.run_ic():
                    failure = "JSBSim could not initialize the condition"
                else:
                    fdm.do_trim(1)  # 1 = tFull: all six accelerations to zero
            except jsbsim.BaseError as error:  # TrimFailureError and its kin
                failure = f"JSBSim's trim failed ({error})"
            x, u = self._read_state(fdm), self._read_controls(fdm)
        residual = float(np.linalg.norm(self.derivatives(x, u)[_TRIMMED]))
        if failure or not residual <= TRIM_RESIDUAL_TOLERANCE:
            reason = failure or (
                "the trimmed surfaces do not hold through the FCS bypass "
                f"(tolerance {TRIM_RESIDUAL_TOLERANCE:g})"
            )
            raise TrimError(f"{self.name} at {condition}: {reason}; residual {residual:.3g}")
        return TrimPoint(
            aircraft=self.name,
            condition=condition,
            state=dict(zip(STATE_NAMES, x.tolist(), strict=True)),
            controls=dict(zip(CONTROL_NAMES, u.tolist(), strict=True)),
            outputs=dict(zip(OUTPUT_NAMES, self.outputs(x, u).tolist(), strict=True)),
            residual=residual,
            notes=(
                "trimmed by JSBSim FGTrim (tFull) with the aircraft's FCS in the loop",
                f"the aircraft's own mass properties: {mass}",
                "no engine state: thrust is the engines' steady state at the throttle",
            ),
        )

    def linearize(
        self,
        trim_point: TrimPoint,
        *,
        states: Sequence[str] | None = None,
        inputs: Sequence[str] | None = None,
        outputs: Sequence[str] | None = None,
    ) -> StateSpace:
        """The continuous-time linear model at a trim, by central differences.

        Each variable is stepped by its own amount in its own unit (``_STEPS``).

        Parameters
        ----------
        trim_point
            A trim of this aircraft (``trim_point.aircraft == self.name``).
        states, inputs, outputs
            Subsets to keep, by name; the other states are dropped with their coupling
            (``StateSpace.reduce_states``). None keeps everything.
        """
        if trim_point.aircraft != self.name:
            raise ValueError(f"a trim of {trim_point.aircraft!r} cannot linearize {self.name}")
        x0 = np.array([trim_point.state[n] for n in STATE_NAMES], dtype=np.float64)
        u0 = np.array([trim_point.controls[n] for n in CONTROL_NAMES], dtype=np.float64)
        columns = []
        for names, moves_x in ((STATE_NAMES, True), (CONTROL_NAMES, False)):
            for i, var in enumerate(names):
                step = np.zeros(len(names))
                step[i] = _STEPS[var]
                plus = self._both(x0 + step, u0) if moves_x else self._both(x0, u0 + step)
                minus = self._both(x0 - step, u0) if moves_x else self._both(x0, u0 - step)
                columns.append((plus - minus) / (2.0 * _STEPS[var]))
        n = len(STATE_NAMES)
        jacobian = np.array(columns, dtype=np.float64).T  # rows: xdot then y; columns: x, u
        model = StateSpace(
            jacobian[:n, :n], jacobian[:n, n:], jacobian[n:, :n], jacobian[n:, n:],
            states=STATE_NAMES, inputs=CONTROL_NAMES, outputs=OUTPUT_NAMES,
        )  # fmt: skip
        if states is not None:
            model = model.reduce_states(states)
        return model.select(inputs=inputs, outputs=outputs)

    # -- inside ----------------------------------------------------------------------------
    def _evaluate(self, x: FloatArray, u: FloatArray) -> None:
        """Put JSBSim at ``(x, u)`` and run its models without advancing time."""
        x, u = _checked(x, STATE_NAMES, "x"), _checked(u, CONTROL_NAMES, "u")
        vt, alpha, beta, phi, theta, psi, p, q, r, _pn, _pe, alt = x.tolist()
        if vt < _MIN_VT_FPS:
            raise AircraftError(f"vt_fps is {vt}; JSBSim needs at least {_MIN_VT_FPS} ft/s")
        ic = self._ic
        ic["h-sl-ft"].set_double_value(alt)
        # JSBSim's setters change one component at a time and rotate the others through the
        # previous attitude, which would carry the previous call's round-off into this one.
        # So the attitude is first brought exactly to level (two rounds reach exact zeros)
        # and the velocity exactly to rest, and only then set. Angles go before velocities:
        # the angle setters keep the body velocity only when one was the last speed set.
        for key in ("phi-rad", "theta-rad", "psi-true-rad") * 2 + ("vn-fps", "ve-fps", "vd-fps"):
            ic[key].set_double_value(0.0)
        for key, value in (
            ("phi-rad", phi), ("theta-rad", theta), ("psi-true-rad", psi),
            ("u-fps", vt * math.cos(alpha) * math.cos(beta)), ("v-fps", vt * math.sin(beta)),
            ("w-fps", vt * math.sin(alpha) * math.cos(beta)),
            ("p-rad_sec", p), ("q-rad_sec", q), ("r-rad_sec", r),
        ):  # fmt: skip
            ic[key].set_double_value(value)
        for throttle in self._throttles:
            throttle.set_double_value(u[0])
        for control, deflection_deg in zip(CONTROL_NAMES[1:], u[1:].tolist(), strict=True):
            for surface, gain in self._surfaces[control]:
                surface.set_attribute(jsbsim.Attribute.WRITE, True)
                surface.set_double_value(gain * math.radians(deflection_deg))
                surface.set_attribute(jsbsim.Attribute.WRITE, False)
        fdm = self._fdm
        with _quiet():
            fdm.set_trim_status(True)
            try:
                ok = fdm.run_ic()  # the state, from the initial conditions
                # run_ic also copies the initial conditions' "wind" (airspeed less ground
                # speed: zero, up to a round-off the setters carry from call to call) into the
                # atmosphere. Zeroed here, for the same reason as above.
                for wind in self._winds:
                    wind.set_double_value(0.0)
                fdm.suspend_integration()  # dt = 0: run() evaluates without moving the state
                ok = ok and fdm.run()  # the engines' inputs, with the wind at zero
                propulsion = fdm.get_propulsion()
                propulsion.init_running(-1)  # the engines from a fixed start, not the last call
                # init_running also resets engine commands (a piston's mixture) that systems
                # recompute a pass later: passes to settle before the engines' steady state,
                # which uses the inputs of the last pass (JSBSim issue #1440).
                for _ in range(_SETTLING_PASSES):
                    ok = ok and fdm.run()
                propulsion.get_steady_state()
                # Alpha-dot and beta-dot, which some aerodynamic models read (the c172x's
                # Cm_alphadot), are computed from the body accelerations of the pass before:
                # an algebraic loop that JSBSim's time stepping closes one frame late. Passes
                # repeat until the accelerations are at their fixed point, to the bit, so that
                # none of the previous call's accelerations is left in them.
                previous: list[float] = []
                for _ in range(_MAX_LOOP_PASSES):
                    ok = ok and fdm.run()
                    accelerations = [a.get_double_value() for a in self._loop]
                    if accelerations == previous:
                        break
                    previous = accelerations
            finally:
                fdm.resume_integration()
                fdm.set_trim_status(False)
        if not ok:
            raise RuntimeError(f"{self.name}: JSBSim could not evaluate the state {x.tolist()}")

    def _read_derivatives(self) -> FloatArray:
        uvw = np.array([n.get_double_value() for n in self._uvw])
        uvw_dot = np.array([n.get_double_value() for n in self._uvw_dot])
        (u, v, w), (u_dot, v_dot, w_dot) = uvw, uvw_dot
        vt = float(np.linalg.norm(uvw))
        vt_dot = float(uvw @ uvw_dot) / vt
        uw2 = u * u + w * w
        alpha_dot = (u * w_dot - w * u_dot) / uw2  # alpha = atan2(w, u)
        beta_dot = (v_dot * vt - v * vt_dot) / (vt * math.sqrt(uw2))  # beta = asin(v / vt)
        rates = [n.get_double_value() for n in self._rates]
        return np.array([vt_dot, alpha_dot, beta_dot, *rates], dtype=np.float64)

    def _read_outputs(self) -> FloatArray:
        return np.array([n.get_double_value() * k for n, k in self._outputs], dtype=np.float64)

    def _both(self, x: FloatArray, u: FloatArray) -> FloatArray:  # one evaluation, both
        self._evaluate(x, u)
        return np.concatenate([self._read_derivatives(), self._read_outputs()])

    def _read_state(self, fdm: jsbsim.FGFDMExec) -> FloatArray:
        """The state of a trimmed JSBSim, with pn_ft and pe_ft at zero."""
        values = [fdm[p] for p in ("velocities/vt-fps", "aero/alpha-rad", "aero/beta-rad",
                                   "attitude/phi-rad", "attitude/theta-rad", "attitude/psi-rad",
                                   "velocities/p-rad_sec", "velocities/q-rad_sec",
                                   "velocities/r-rad_sec")]  # fmt: skip
        values[5] = math.remainder(values[5], math.tau)  # JSBSim's psi runs from 0 to 2 pi
        return np.array([*values, 0.0, 0.0, fdm["position/h-sl-ft"]], dtype=np.float64)

    def _read_controls(self, fdm: jsbsim.FGFDMExec) -> FloatArray:
        """Throttle, and the deflections (deg) the FCS produced: for two links (l - r) / 2."""
        values = [fdm["fcs/throttle-cmd-norm"]]
        for control in CONTROL_NAMES[1:]:
            links = self._links[control]
            fit = sum(link.gain * fdm[link.prop] for link in links)
            values.append(math.degrees(fit / sum(link.gain**2 for link in links)))
        return np.array(values, dtype=np.float64)

    def _check_surfaces(self) -> None:
        """Refuse an aircraft on which a surface control moves no aerodynamic moment."""
        x = np.zeros(len(STATE_NAMES))
        x[STATE_NAMES.index("vt_fps")], x[STATE_NAMES.index("alt_ft")] = 300.0, 5000.0
        u = np.zeros(len(CONTROL_NAMES))
        moments = slice(STATE_NAMES.index("p_radps"), STATE_NAMES.index("r_radps") + 1)
        base = self.derivatives(x, u)[moments]
        for i, control in enumerate(CONTROL_NAMES[1:], start=1):
            moved = u.copy()
            moved[i] = 3.0
            if np.allclose(self.derivatives(x, moved)[moments], base, rtol=0.0, atol=1e-9):
                props = ", ".join(link.prop for link in self._links[control])
                raise ValueError(
                    f"{self.name}: {control} ({props}) moves no aerodynamic moment; this "
                    "aircraft's aerodynamics read other surface properties"
                )


def _checked(value: FloatArray, names: tuple[str, ...], kind: str) -> FloatArray:
    array = np.asarray(value, dtype=np.float64)
    if array.shape != (len(names),):
        raise ValueError(f"{kind} has shape {array.shape} but should be ({len(names)},)")
    bad = np.flatnonzero(~np.isfinite(array))
    if bad.size:
        raise ValueError(f"{kind}[{names[bad[0]]!r}] is {array[bad[0]]}; it must be finite")
    return array


__all__ = [
    "CONTROL_NAMES", "OUTPUT_NAMES", "STATE_NAMES", "TRIM_RESIDUAL_TOLERANCE",
    "JSBSimAircraft", "SurfaceLink", "UnknownAircraftError", "available_aircraft",
]  # fmt: skip
