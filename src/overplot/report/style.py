"""The hard copy's colours, line styles and page size (the colours are the page's own:
``overplot.palette``)."""

from __future__ import annotations

from overplot.palette import EVENT_COLOURS, MARKER_COLOUR, TRACES
from overplot.palette import TRACE_COLOURS as COLOURS

__all__ = [
    "BAND",
    "COLOURS",
    "EVENT_COLOURS",
    "LIMIT_COLOUR",
    "MARKER_COLOUR",
    "PAGE_SIZE_IN",
    "STYLES",
]

STYLES = {"linear": "-", "nonlinear": "--"}  # dashed: the flight shows through where they agree
PAGE_SIZE_IN = (11.69, 8.27)  # A4 landscape
BAND = TRACES["linear"]  # the tolerance band, as the page shades it about the linear prediction
LIMIT_COLOUR = EVENT_COLOURS["rate_saturation"]  # a card's limits, dashed
