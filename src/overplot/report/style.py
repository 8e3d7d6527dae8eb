"""The hard copy's colours, line styles and page size."""

from __future__ import annotations

COLOURS = {"flight": "#111111", "linear": "#1f5fbf", "nonlinear": "#e07b00"}
EVENT_COLOURS = {
    "rate_saturation": "#d62728",
    "position_limit": "#9467bd",
    "divergence": "#ff9896",
    "dropout": "#bbbbbb",
    "stale": "#bbbbbb",
}
STYLES = {"linear": "-", "nonlinear": "--"}  # dashed: the flight shows through where they agree
PAGE_SIZE_IN = (11.69, 8.27)  # A4 landscape
LIMIT_COLOUR = "#d62728"  # a card's limits, dashed
