"""Channel names and schemas (ordered channel sets).

A channel name is lower snake case and ends in its unit (``q_dps``, ``nz_g``), or is one of
the dimensionless names of ``units.DIMENSIONLESS`` (``mach``, ``throttle``, ``t``).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field

from overplot.errors import ChannelNameError
from overplot.units import Unit, unit_of

_NAME = re.compile(r"^[a-z][a-z0-9]*(_[a-z0-9]+)*$")
NAME_PATTERN = _NAME.pattern  # the rule as a regular expression (the page checks names with it)

# The standard channels of DESIGN.md, in display order.
STANDARD_CHANNELS: tuple[str, ...] = (
    "alpha_deg", "beta_deg", "q_dps", "p_dps", "r_dps", "theta_deg", "phi_deg",
    "nz_g", "ny_g", "vt_fps", "mach", "alt_ft", "qbar_psf",
    "elevator_deg", "aileron_deg", "rudder_deg", "canard_deg", "flap_deg", "strake_deg",
    "stick_pitch_in", "stick_roll_in", "pedal_in", "throttle",
)  # fmt: skip

# The pilot's controls, in inches: what a maneuver's inputs and the control laws read.
PILOT_CONTROLS: tuple[str, ...] = ("stick_pitch_in", "stick_roll_in", "pedal_in")
MANEUVER_QUIET_S = 3.0
"""A maneuver ends when its inputs have been quiet this long, s: inputs closer than this are
one maneuver (Fig. 7's pulse and doublets), live (``compare.maneuver``) and in a file's
windows (``analysis.windows``) alike, so both number a flight's maneuvers the same way."""
# The primary surfaces, degrees: the F-16's (and the demonstrator's) three, which the
# simulator and the nonlinear predictor fly.
PRIMARY_SURFACES: tuple[str, ...] = ("elevator_deg", "aileron_deg", "rudder_deg")
# Every surface channel of DESIGN.md: the primary ones, then an X-29's canard, flaps, strakes.
SURFACES: tuple[str, ...] = (*PRIMARY_SURFACES, "canard_deg", "flap_deg", "strake_deg")


def surface_rate(surface: str) -> str:
    """The channel of a surface position's rate of change: ``elevator_deg`` -> ``elevator_dps``
    (the surface-rate panels' channel, the session's display rate of the surface)."""
    return surface.removesuffix("_deg") + "_dps"


def validate_name(name: str) -> Unit | None:
    """Check a channel, state or signal name; return its unit (None when dimensionless).

    Raises
    ------
    ChannelNameError
        When the name is not lower snake case or carries no known unit suffix.
    """
    if not isinstance(name, str) or not _NAME.match(name):
        raise ChannelNameError(f"channel name {name!r} is not lower snake case")
    try:
        return unit_of(name)
    except KeyError as exc:
        raise ChannelNameError(str(exc.args[0])) from None


@dataclass(frozen=True)
class Schema:
    """An ordered set of channel names, each validated, with an index by name."""

    names: tuple[str, ...]
    _index: dict[str, int] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        seen: set[str] = set()
        for name in self.names:
            validate_name(name)
            if name in seen:
                raise ChannelNameError(f"channel {name!r} appears twice in the schema")
            seen.add(name)
        object.__setattr__(self, "_index", {n: i for i, n in enumerate(self.names)})

    @classmethod
    def of(cls, names: Iterable[str]) -> Schema:
        return cls(tuple(names))

    def index(self, name: str) -> int:
        try:
            return self._index[name]
        except KeyError:
            raise KeyError(f"channel {name!r} is not in the schema {list(self.names)}") from None

    def indices(self, names: Sequence[str]) -> list[int]:
        return [self.index(n) for n in names]

    def __contains__(self, name: object) -> bool:
        return name in self._index

    def __iter__(self) -> Iterator[str]:
        return iter(self.names)

    def __len__(self) -> int:
        return len(self.names)
