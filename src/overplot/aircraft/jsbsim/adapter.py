"""Any aircraft shipped with JSBSim, behind overplot's ``AircraftModel`` interface.

JSBSim (the ``jsbsim`` wheel) is an independent 6-DOF flight dynamics model; ``JSBSimAircraft``
offers its aircraft with the states, controls and channels of overplot's own F-16, so that
trims, linear models and simulations can be cross-checked against a second implementation.

An evaluation writes the state into JSBSim's initial conditions (``ic/...``) and the surface
deflections straight into the properties that the aerodynamic model reads, made read-only so
that the flight-control system, which still runs for everything else, cannot overwrite them
(the "FCS bypass", ``mapping.PropertyMap``). All models then run with the time step at zero,
in JSBSim's trim mode (actuators and filters at their steady state) and with the engines at
their steady state (``fdm.run_frozen``): the result depends on ``(x, u)`` alone, up to a few
parts in 1e15 of round-off. Engine dynamics are not a state. Sign conventions, property names
and the aircraft tried: ``docs/jsbsim.md``. Not thread-safe: one ``JSBSimAircraft`` per thread.
"""

from __future__ import annotations

from collections.abc import Sequence

import jsbsim
import numpy as np

from overplot.aircraft.jsbsim.fdm import new_fdm, quiet, run_frozen, shipped_aircraft
from overplot.aircraft.jsbsim.mapping import (
    CONTROL_NAMES,
    OUTPUT_NAMES,
    STATE_NAMES,
    PropertyMap,
    SurfaceLink,
)
from overplot.aircraft.jsbsim.trim import linearize_by_steps, trim_straight_and_level
from overplot.aircraft.model import (
    FlightCondition,
    FloatArray,
    HasOwnLinearization,
    HasOwnTrim,
    TrimPoint,
)
from overplot.lti.statespace import StateSpace


class JSBSimAircraft(HasOwnTrim, HasOwnLinearization):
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
    ``pe_ft`` do not move the aircraft (see ``fdm.REFERENCE_LATITUDE_RAD``). ``throttle`` is
    the pilot's lever, 0 to 1, on every engine (``fcs/throttle-cmd-norm[i]``, through the
    aircraft's own mapping: on the f16 0.5 is military power, 1 full afterburner); the
    surfaces are the deflections the aerodynamics read (``surface_links``), in degrees.
    Trim and linearization are the aircraft's own (``HasOwnTrim``, ``HasOwnLinearization``).
    """

    def __init__(self, name: str) -> None:
        self._aircraft = shipped_aircraft(name)
        with quiet():
            self._fdm = new_fdm(self._aircraft)
        self._map = PropertyMap(self._fdm)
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
        return dict(self._map.links)

    @property
    def fdm(self) -> jsbsim.FGFDMExec:
        """The JSBSim instance the evaluations run on (to check them against JSBSim itself).
        Writing to it changes nothing an evaluation reads: each one sets every input."""
        return self._fdm

    def derivatives(self, x: FloatArray, u: FloatArray) -> FloatArray:
        """The state derivative at ``(x, u)``, in the states' units per second.

        ``d(vt, alpha, beta)/dt`` from JSBSim's body accelerations (``accelerations/udot-ft_sec2``
        ...), the others as JSBSim gives them (``mapping.RATE_PROPERTIES``). Its Euler-angle
        rates leave out the local frame's transport rate (v / R: 3e-5 rad/s at 600 ft/s).
        """
        self._evaluate(x, u)
        return self._map.read_derivatives()

    def outputs(self, x: FloatArray, u: FloatArray) -> FloatArray:
        """The standard output channels at ``(x, u)``.

        ``nz_g``, ``ny_g``: JSBSim's load factors at the centre of gravity (``accelerations/Nz``,
        ``Ny``), the specific force along body -z and +y over standard gravity: +1 in level
        flight (0.998 at 45 deg N, the Earth's rotation lightening the aircraft) and negative
        for a positive sideslip on a stable airframe.
        """
        self._evaluate(x, u)
        return self._map.read_outputs()

    def derivatives_and_outputs(self, x: FloatArray, u: FloatArray) -> FloatArray:
        """``derivatives`` then ``outputs``, concatenated, from one evaluation."""
        self._evaluate(x, u)
        return np.concatenate([self._map.read_derivatives(), self._map.read_outputs()])

    # -- trim and linearization ----------------------------------------------------------------
    def trim(self, condition: FlightCondition) -> TrimPoint:
        """Straight-and-level trim by JSBSim's own trim (FGTrim, mode tFull).

        JSBSim trims with the aircraft's flight-control system in the loop, moving the pilot's
        commands (pitch trim, aileron, rudder, throttle) and solving for alpha, beta and bank
        at gamma = 0. The surface deflections it arrives at are then re-evaluated through the
        FCS bypass, and the trim is accepted only if those derivatives stay within
        ``trim.TRIM_RESIDUAL_TOLERANCE``. Every trim uses a fresh JSBSim instance.

        Raises
        ------
        TrimError
            JSBSim's trim failed, or its result does not hold through the bypass; the message
            gives the condition and the residual.
        AircraftError
            (a ``ValueError``) a turn or a pull-up was asked for, or ``weight_lb`` or ``xcg``
            was given: the adapter flies the aircraft's own mass properties, which the
            message reports.
        """
        return trim_straight_and_level(self, condition)

    def linearize(
        self,
        trim_point: TrimPoint,
        *,
        states: Sequence[str] | None = None,
        inputs: Sequence[str] | None = None,
        outputs: Sequence[str] | None = None,
    ) -> StateSpace:
        """The continuous-time linear model at a trim, by central differences.

        Each variable is stepped by its own amount in its own unit (``trim.STEPS``).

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
        return linearize_by_steps(
            self.derivatives_and_outputs, trim_point, states=states, inputs=inputs,
            outputs=outputs,
        )  # fmt: skip

    # -- inside ----------------------------------------------------------------------------
    def _evaluate(self, x: FloatArray, u: FloatArray) -> None:
        """Put JSBSim at ``(x, u)`` and run its models without advancing time."""
        self._map.write(x, u)
        if not run_frozen(self._fdm, winds=self._map.winds, accelerations=self._map.accelerations):
            state = np.asarray(x).tolist()
            raise RuntimeError(f"{self.name}: JSBSim could not evaluate the state {state}")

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
                props = ", ".join(link.prop for link in self._map.links[control])
                raise ValueError(
                    f"{self.name}: {control} ({props}) moves no aerodynamic moment; this "
                    "aircraft's aerodynamics read other surface properties"
                )
