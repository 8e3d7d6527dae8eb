"""overplot's states, controls and output channels, and the JSBSim properties behind them.

The names and units are those of overplot's own F-16 (without its engine state); the tables
of which property carries what, and the signs: ``docs/jsbsim.md``. ``PropertyMap`` writes a
``(x, u)`` into a loaded aircraft's initial conditions and surfaces, and reads the
derivatives and the channels back.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import jsbsim
import numpy as np

from overplot.aircraft.jsbsim.fdm import property_node
from overplot.aircraft.model import FloatArray
from overplot.errors import AircraftError
from overplot.units import DEG_PER_RAD

STATE_NAMES = (
    "vt_fps", "alpha_rad", "beta_rad", "phi_rad", "theta_rad", "psi_rad",
    "p_radps", "q_radps", "r_radps", "pn_ft", "pe_ft", "alt_ft",
)  # fmt: skip
CONTROL_NAMES = ("throttle", "elevator_deg", "aileron_deg", "rudder_deg")
OUTPUT_NAMES = (
    "alpha_deg", "beta_deg", "p_dps", "q_dps", "r_dps", "theta_deg", "phi_deg",
    "nz_g", "ny_g", "vt_fps", "mach", "alt_ft", "qbar_psf",
)  # fmt: skip

# The output channels: JSBSim property and the factor to the channel's unit, in OUTPUT_NAMES
# order. p, q, r are relative to the Earth, like the states (no wind, so also to the air).
OUTPUT_PROPERTIES = (
    ("aero/alpha-deg", 1.0), ("aero/beta-deg", 1.0), ("velocities/p-rad_sec", DEG_PER_RAD),
    ("velocities/q-rad_sec", DEG_PER_RAD), ("velocities/r-rad_sec", DEG_PER_RAD),
    ("attitude/theta-deg", 1.0), ("attitude/phi-deg", 1.0), ("accelerations/Nz", 1.0),
    ("accelerations/Ny", 1.0), ("velocities/vt-fps", 1.0), ("velocities/mach", 1.0),
    ("position/h-sl-ft", 1.0), ("aero/qbar-psf", 1.0),
)  # fmt: skip
# The derivatives JSBSim gives as they are, for STATE_NAMES[3:] (phi_rad on).
RATE_PROPERTIES = (
    "velocities/phidot-rad_sec", "velocities/thetadot-rad_sec", "velocities/psidot-rad_sec",
    "accelerations/pdot-rad_sec2", "accelerations/qdot-rad_sec2", "accelerations/rdot-rad_sec2",
    "velocities/v-north-fps", "velocities/v-east-fps", "velocities/h-dot-fps",
)  # fmt: skip
BODY_ACCELERATIONS = tuple(f"accelerations/{c}dot-ft_sec2" for c in "uvw")
# The state of a trimmed JSBSim, STATE_NAMES[:9] (pn_ft and pe_ft are not read).
_TRIMMED_STATE_PROPERTIES = (
    "velocities/vt-fps", "aero/alpha-rad", "aero/beta-rad", "attitude/phi-rad",
    "attitude/theta-rad", "attitude/psi-rad", "velocities/p-rad_sec", "velocities/q-rad_sec",
    "velocities/r-rad_sec",
)  # fmt: skip
_IC_KEYS = (
    "h-sl-ft", "phi-rad", "theta-rad", "psi-true-rad", "vn-fps", "ve-fps", "vd-fps",
    "u-fps", "v-fps", "w-fps", "p-rad_sec", "q-rad_sec", "r-rad_sec",
)  # fmt: skip
MIN_VT_FPS = 1.0  # alpha and beta are undefined at rest


@dataclass(frozen=True)
class SurfaceLink:
    """A JSBSim property that a control drives: ``value_rad = gain * radians(deflection)``."""

    prop: str
    gain: float


def surface_links(fdm: jsbsim.FGFDMExec) -> dict[str, tuple[SurfaceLink, ...]]:
    """The properties each surface control drives: JSBSim's standard surface properties.

    ``aileron_deg`` keeps overplot's sign (docs/channels.md, Stevens & Lewis: positive is the
    right aileron trailing edge down, a left rolling moment), the opposite of JSBSim's, whose
    positive aileron rolls right (docs/jsbsim.md): so the f16's ``fcs/aileron-pos-rad`` is
    read with gain -1, and an antisymmetric pair (left = -right) as (right - left) / 2, the
    negative of the c172x's ``fcs/effective-aileron-pos``. One channel name, one sign, for
    every aircraft: a JSBSim aircraft's derivatives compare with the F-16's directly.
    """
    if fdm.get_property_manager().hasNode("fcs/aileron-pos-rad"):
        aileron: tuple[SurfaceLink, ...] = (SurfaceLink("fcs/aileron-pos-rad", -1.0),)
    else:
        aileron = (SurfaceLink("fcs/left-aileron-pos-rad", -1.0),
                   SurfaceLink("fcs/right-aileron-pos-rad", 1.0))  # fmt: skip
    return {
        "elevator_deg": (SurfaceLink("fcs/elevator-pos-rad", 1.0),),
        "aileron_deg": aileron,
        "rudder_deg": (SurfaceLink("fcs/rudder-pos-rad", 1.0),),
    }


def surface_deflections_deg(
    fdm: jsbsim.FGFDMExec, links: dict[str, tuple[SurfaceLink, ...]]
) -> dict[str, float]:
    """The deflection of each surface control now, degrees: the least-squares fit of its
    links (for a pair of gains -1 and +1, (right - left) / 2)."""
    values = {}
    for control, driven in links.items():
        fit = sum(link.gain * fdm[link.prop] for link in driven)
        values[control] = math.degrees(fit / sum(link.gain**2 for link in driven))
    return values


def trimmed_state(fdm: jsbsim.FGFDMExec) -> FloatArray:
    """The state of a trimmed JSBSim, in STATE_NAMES order, with pn_ft and pe_ft at zero."""
    values = [fdm[p] for p in _TRIMMED_STATE_PROPERTIES]
    values[5] = math.remainder(values[5], math.tau)  # JSBSim's psi runs from 0 to 2 pi
    return np.array([*values, 0.0, 0.0, fdm["position/h-sl-ft"]], dtype=np.float64)


def trimmed_controls(fdm: jsbsim.FGFDMExec) -> FloatArray:
    """Throttle and the deflections (deg) the FCS produced, in CONTROL_NAMES order."""
    deflections = surface_deflections_deg(fdm, surface_links(fdm))
    values = [fdm["fcs/throttle-cmd-norm"], *(deflections[c] for c in CONTROL_NAMES[1:])]
    return np.array(values, dtype=np.float64)


def checked(value: FloatArray, names: tuple[str, ...], kind: str) -> FloatArray:
    """``value`` as a float vector of ``len(names)`` finite entries, or a ValueError naming
    the first bad one."""
    array = np.asarray(value, dtype=np.float64)
    if array.shape != (len(names),):
        raise ValueError(f"{kind} has shape {array.shape} but should be ({len(names)},)")
    bad = np.flatnonzero(~np.isfinite(array))
    if bad.size:
        raise ValueError(f"{kind}[{names[bad[0]]!r}] is {array[bad[0]]}; it must be finite")
    return array


class PropertyMap:
    """The properties of one loaded aircraft that an evaluation writes and reads, as nodes.

    Building it makes the driven surface properties read-only (the FCS bypass): the
    aircraft's flight-control system still runs but cannot overwrite them; ``write`` unlocks,
    writes and locks again.
    """

    def __init__(self, fdm: jsbsim.FGFDMExec) -> None:
        def node(path: str) -> jsbsim.FGPropertyNode:
            return property_node(fdm, path)

        self.ic = {key: node(f"ic/{key}") for key in _IC_KEYS}
        self.winds = tuple(node(f"atmosphere/wind-{d}-fps") for d in ("north", "east", "down"))
        self.uvw = tuple(node(f"velocities/{c}-fps") for c in "uvw")
        self.uvw_dot = tuple(node(p) for p in BODY_ACCELERATIONS)
        self.rates = tuple(node(p) for p in RATE_PROPERTIES)
        # The body accelerations u, v, w, p, q, r: their fixed point closes the alpha-dot loop.
        self.accelerations = self.uvw_dot + self.rates[3:6]
        self.outputs = tuple((node(p), factor) for p, factor in OUTPUT_PROPERTIES)
        n_engines = fdm.get_propulsion().get_num_engines()
        self.throttles = tuple(node(f"fcs/throttle-cmd-norm[{i}]") for i in range(n_engines))
        self.links = surface_links(fdm)
        self.surfaces = {
            control: tuple((node(link.prop), link.gain) for link in links)
            for control, links in self.links.items()
        }
        for driven in self.surfaces.values():
            for surface, _ in driven:
                surface.set_attribute(jsbsim.Attribute.WRITE, False)  # the FCS bypass

    def write(self, x: FloatArray, u: FloatArray) -> None:
        """Put ``(x, u)`` into the initial conditions, the throttles and the surfaces."""
        x, u = checked(x, STATE_NAMES, "x"), checked(u, CONTROL_NAMES, "u")
        vt, alpha, beta, phi, theta, psi, p, q, r, _pn, _pe, alt = x.tolist()
        if vt < MIN_VT_FPS:
            raise AircraftError(f"vt_fps is {vt}; JSBSim needs at least {MIN_VT_FPS} ft/s")
        ic = self.ic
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
        for throttle in self.throttles:
            throttle.set_double_value(u[0])
        for control, deflection_deg in zip(CONTROL_NAMES[1:], u[1:].tolist(), strict=True):
            for surface, gain in self.surfaces[control]:
                surface.set_attribute(jsbsim.Attribute.WRITE, True)
                surface.set_double_value(gain * math.radians(deflection_deg))
                surface.set_attribute(jsbsim.Attribute.WRITE, False)

    def read_derivatives(self) -> FloatArray:
        """The state derivative, STATE_NAMES order: ``d(vt, alpha, beta)/dt`` from the body
        velocities and accelerations (``alpha = atan2(w, u)``, ``beta = asin(v / vt)``,
        JSBSim's definitions), the rest as JSBSim gives them (RATE_PROPERTIES)."""
        uvw = np.array([n.get_double_value() for n in self.uvw])
        uvw_dot = np.array([n.get_double_value() for n in self.uvw_dot])
        (u, v, w), (u_dot, v_dot, w_dot) = uvw, uvw_dot
        vt = float(np.linalg.norm(uvw))
        vt_dot = float(uvw @ uvw_dot) / vt
        uw2 = u * u + w * w
        alpha_dot = (u * w_dot - w * u_dot) / uw2
        beta_dot = (v_dot * vt - v * vt_dot) / (vt * math.sqrt(uw2))
        rates = [n.get_double_value() for n in self.rates]
        return np.array([vt_dot, alpha_dot, beta_dot, *rates], dtype=np.float64)

    def read_outputs(self) -> FloatArray:
        """The output channels, OUTPUT_NAMES order, in their units."""
        return np.array([n.get_double_value() * k for n, k in self.outputs], dtype=np.float64)
