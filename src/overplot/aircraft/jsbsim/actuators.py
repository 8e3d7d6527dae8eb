"""The limits of a JSBSim aircraft's surface actuators, read from its flight-control XML.

Each overplot surface (``mapping.surface_links``) is traced back from the property the
aerodynamics read, component by component, to the one that limits it:

- an ``<actuator>``: its ``<rate_limit>`` (rad/s) and ``<clipto>`` (rad);
- a ``<kinematic>``: its ``<traverse>`` (the rate between two settings is their distance
  over the setting's ``<time>``; the travel, the first and last settings);
- any other component with a ``<clipto>``: a travel limit only (no rate limit);
- through an ``<aerosurface_scale>`` (the limits scaled from its ``<domain>``, -1..1 by
  default, to its ``<range>``) and a sign (an ``<input>`` of ``-prop``).

The f16 has no ``<actuator>``: its elevator and rudder are ``<kinematic>`` components (0.3 and
0.4 s from stop to stop) scaled to radians, its aileron the clipped roll command scaled to
radians, with no rate limit at all (the kinematic ``fcs/aileron-position`` drives the
flaperons, which the aerodynamics do not read). Numbers and sources: ``docs/jsbsim.md``.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import jsbsim

from overplot.aircraft.jsbsim.fdm import new_fdm, quiet, shipped_aircraft
from overplot.aircraft.jsbsim.mapping import surface_links
from overplot.errors import AircraftError
from overplot.lti.card import SurfaceLimits

_MAX_DEPTH = 10  # components between the surface and its limiting one
# A travel beyond this is not a surface's in radians (a range given in degrees, a clip of
# another quantity): refused rather than recorded as the truth.
MAX_TRAVEL_DEG = 90.0


@dataclass(frozen=True)
class _Limits:
    """A property's limits on the way back: travel [lo, hi] and rate (None: unlimited)."""

    lo: float
    hi: float
    rate: float | None

    def scaled(self, gain: float) -> _Limits:
        lo, hi = sorted((self.lo * gain, self.hi * gain))
        return _Limits(lo, hi, None if self.rate is None else self.rate * abs(gain))


def aircraft_xml(name: str) -> Path:
    """The main XML file of the JSBSim aircraft ``name`` (``"f16"`` or ``"jsbsim:f16"``)."""
    aircraft = shipped_aircraft(name)
    return Path(jsbsim.get_default_root_dir()) / "aircraft" / aircraft / f"{aircraft}.xml"


def _property(component: ET.Element) -> str:
    """The property a component writes: its ``<output>``, else its name made a property name
    as JSBSim does (lower case, spaces as hyphens; without a folder, under ``fcs/``)."""
    output = component.findtext("output")
    if output:
        return output.strip()
    name = component.get("name", "").strip().lower().replace(" ", "-")
    return name if "/" in name else f"fcs/{name}"


def _number(element: ET.Element | None, tag: str, where: str) -> float:
    text = element.findtext(tag) if element is not None else None
    try:
        return float(text or "")
    except ValueError:
        raise AircraftError(f"{where}: <{tag}> is {text!r}, not a number") from None


def _clipto(component: ET.Element, where: str) -> tuple[float, float] | None:
    clip = component.find("clipto")
    if clip is None:
        return None
    return _number(clip, "min", where), _number(clip, "max", where)


def _kinematic(component: ET.Element, where: str) -> _Limits:
    settings = component.findall("traverse/setting")
    positions = [_number(s, "position", where) for s in settings]
    times = [_number(s, "time", where) for s in settings]
    rates = {(b - a) / t for a, b, t in zip(positions, positions[1:], times[1:], strict=False)}
    if len(positions) < 2 or len(rates) != 1 or not all(t > 0 for t in times[1:]):
        raise AircraftError(f"{where}: a traverse of one rate was expected, got {rates}")
    return _Limits(positions[0], positions[-1], rates.pop())


def _aerosurface_scale(component: ET.Element, upstream: _Limits, where: str) -> _Limits:
    domain, scale = component.find("domain"), component.find("range")
    in_lo, in_hi = (-1.0, 1.0) if domain is None else (
        _number(domain, "min", where), _number(domain, "max", where))  # fmt: skip
    out_lo, out_hi = _number(scale, "min", where), _number(scale, "max", where)
    if component.findtext("zero_centered", "true").strip().lower() in ("false", "0"):
        raise AircraftError(f"{where}: only a zero-centred scale is read")
    # Zero-centred: each side of zero is scaled on its own (JSBSim's FGGain).
    up, down = out_hi / in_hi, out_lo / in_lo
    if math.isclose(up, down, rel_tol=1e-12):
        return upstream.scaled(up)
    if upstream.rate is not None:  # one rate limit would be two surface rates
        raise AircraftError(f"{where}: a rate limit through an asymmetric scale is not read")
    lo, hi = (x * (up if x > 0 else down) for x in (upstream.lo, upstream.hi))
    return _Limits(lo, hi, None)


def _trace(components: dict[str, ET.Element], prop: str, where: str, depth: int = 0) -> _Limits:
    component = components.get(prop)
    if component is None or depth > _MAX_DEPTH:
        raise AircraftError(f"{where}: no flight-control component limits {prop!r}")
    here = f"{where} <{component.tag} name={component.get('name')!r}>"
    if component.tag == "actuator":
        clip = _clipto(component, here)
        if clip is None:
            raise AircraftError(f"{here}: an actuator without <clipto>")
        has_rate = component.find("rate_limit") is not None
        rate = _number(component, "rate_limit", here) if has_rate else None
        return _Limits(*clip, rate)
    if component.tag == "kinematic":
        return _kinematic(component, here)
    if component.tag == "aerosurface_scale":
        source = (component.findtext("input") or "").strip()
        sign = -1.0 if source.startswith("-") else 1.0
        upstream = _trace(components, source.lstrip("-"), where, depth + 1).scaled(sign)
        return _aerosurface_scale(component, upstream, here)
    clip = _clipto(component, here)
    if clip is None:
        raise AircraftError(f"{here}: neither an actuator nor a limit")
    return _Limits(*clip, None)


@cache
def actuator_limits(name: str) -> dict[str, SurfaceLimits]:
    """Each surface's travel (deg, overplot's sign) and rate limit (deg/s; None where the
    FCS has none) of the JSBSim aircraft ``name``, from its XML."""
    path = aircraft_xml(name)
    root = ET.parse(path).getroot()
    # Keyed by the property written; where two components write one (the f16's yaw PID and
    # its rudder kinematic both write fcs/rudder-pos-norm), the later one, which JSBSim runs
    # last, is the one the next component reads.
    components = {
        _property(c): c
        for section in (*root.iter("flight_control"), *root.iter("system"))
        for channel in section.iter("channel")
        for c in channel
    }
    with quiet():
        links = surface_links(new_fdm(shipped_aircraft(name)))
    limits = {}
    for surface, driven in links.items():
        # overplot's deflection from each property it is read from (a pair: both must allow it)
        found = [
            _trace(components, link.prop, f"{path.name} {surface}").scaled(
                math.degrees(1.0) / link.gain
            )
            for link in driven
        ]
        rates = [f.rate for f in found if f.rate is not None]
        if any(max(-f.lo, f.hi) > MAX_TRAVEL_DEG for f in found):
            raise AircraftError(f"{path.name} {surface}: a travel beyond {MAX_TRAVEL_DEG} deg")
        limits[surface] = SurfaceLimits(
            min=max(f.lo for f in found),
            max=min(f.hi for f in found),
            rate_dps=min(rates) if rates else None,
        )
    return limits
