"""What the page reads from the server besides the session: the channel description
(``GET /api/channels``, ``channel_catalog``) and the palette as CSS custom properties
(``GET /palette.css``, rendered from ``overplot.palette``; the page links it before
``display.css`` and its charts read the properties).

``ROUTES`` go into the app's routes (``app.create_app``).
"""

from __future__ import annotations

from collections.abc import Mapping

from starlette.requests import Request
from starlette.responses import JSONResponse, Response
from starlette.routing import Route

from overplot.palette import EVENTS, MARKER_COLOUR, TRACES, Swatch
from overplot.server import channel_catalog


def _properties(prefix: str, swatch: Swatch) -> list[str]:
    return [
        f"  {prefix}: {swatch.colour};",
        f"  {prefix}-fill: {swatch.rgba(swatch.fill_alpha)};",
        f"  {prefix}-text: {swatch.text};",
    ]


def palette_css(
    traces: Mapping[str, Swatch] = TRACES, events: Mapping[str, Swatch] = EVENTS
) -> str:
    """The palette as CSS custom properties of ``:root``: ``--<source>`` (a trace's line),
    ``--<source>-fill`` (its tolerance band), ``--<source>-text`` (its words), and the same
    three of each event kind as ``--ev-<kind>...``; ``--marker`` an engineer's marker."""
    lines = ["/* The trace and event colours, from overplot/palette.py. */", ":root {"]
    for source, swatch in traces.items():
        lines += _properties(f"--{source}", swatch)
    for kind, swatch in events.items():
        lines += _properties(f"--ev-{kind}", swatch)
    lines.append(f"  --marker: {MARKER_COLOUR};")  # an engineer's marker
    return "\n".join([*lines, "}", ""])


_PALETTE_CSS = palette_css()


async def channels(request: Request) -> Response:
    return JSONResponse(channel_catalog.describe())


async def palette(request: Request) -> Response:
    return Response(_PALETTE_CSS, media_type="text/css")


ROUTES = [Route("/api/channels", channels), Route("/palette.css", palette)]
