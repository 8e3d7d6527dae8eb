"""The colours of the traces and of the detector events: the one definition the page and the
hard copies share.

The Okabe-Ito set (Okabe and Ito, "Color Universal Design", 2008), safe for the common
colour-vision deficiencies; the traces also differ by line style (measured solid black, the
linear prediction solid blue, the nonlinear one dashed orange). The page gets these as CSS
custom properties (``server/page_routes.py`` renders ``/palette.css``); the hard copies
(``report``) use the same values with matplotlib.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType


@dataclass(frozen=True)
class Swatch:
    """One colour of the palette: ``colour`` for lines (``#rrggbb``); ``fill_alpha`` the
    opacity of its translucent fills (a tolerance band, an event's span); ``text`` the darker
    shade its words are written in on white, where the colour itself reads too faintly."""

    colour: str
    fill_alpha: float
    text: str

    def rgba(self, alpha: float) -> str:
        """The colour at opacity ``alpha``, as CSS ``rgba()``."""
        r, g, b = (int(self.colour[i : i + 2], 16) for i in (1, 3, 5))
        return f"rgba({r}, {g}, {b}, {alpha:g})"


# Per source: the measured trace ("flight") and each model's prediction.
TRACES: Mapping[str, Swatch] = MappingProxyType(
    {
        "flight": Swatch("#000000", 0.16, "#000000"),
        "linear": Swatch("#0072b2", 0.16, "#0072b2"),  # blue
        "nonlinear": Swatch("#e69f00", 0.18, "#a86f00"),  # orange
        "other": Swatch("#56b4e9", 0.16, "#2a7fb0"),  # sky blue: a source not named above
    }
)

# Per event kind of the detectors (compare/detectors.py).
EVENTS: Mapping[str, Swatch] = MappingProxyType(
    {
        "rate_saturation": Swatch("#d55e00", 0.22, "#a04000"),  # vermillion
        "position_limit": Swatch("#009e73", 0.22, "#006d4f"),  # bluish green
        # the model asked past a limit the surface sat on: the limit's own colour (its words,
        # on the page, tell them apart)
        "demanded_rate": Swatch("#d55e00", 0.22, "#a04000"),
        "demanded_travel": Swatch("#009e73", 0.22, "#006d4f"),
        "divergence": Swatch("#cc79a7", 0.25, "#8a3f6a"),  # reddish purple
        "dropout": Swatch("#787878", 0.25, "#444444"),  # grey: the data is missing
        "stale": Swatch("#787878", 0.25, "#444444"),
    }
)

# The line colour of each source and of each event kind (matplotlib takes them as they are).
TRACE_COLOURS: Mapping[str, str] = MappingProxyType({k: s.colour for k, s in TRACES.items()})
EVENT_COLOURS: Mapping[str, str] = MappingProxyType({k: s.colour for k, s in EVENTS.items()})
MARKER_COLOUR = "#5e3c99"  # dark purple: an engineer's marker, a line across every plot
