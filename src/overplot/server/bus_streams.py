"""``overplot serve --bus URL --stream A --stream B``, or every stream on the bus: one display
server for several engines' streams (docs/bus.md, "Several streams").

Each stream has a display of its own (``bus_display.follower_display``: its follower, feed,
history, session, events and viewers), all on one connection to the bus. ``BusStreams`` is
the app's ``display.DisplaySet``: a request's or a websocket's ``?stream=NAME`` chooses the
display (none: the first), and ``GET /api/streams`` lists them. Asked for every stream
(``EVERY``), it takes each JetStream stream ``OVERPLOT_*`` found at start, and looks for new
ones every ``DISCOVER_S``.
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from nats.errors import Error as NatsError

from overplot.bus.link import BusLink
from overplot.bus.subjects import STREAM_PREFIX, stream_name, stream_of
from overplot.server.app import build_app, start, stop
from overplot.server.bus_display import follower_display, follower_of, serve_until_stopped
from overplot.server.display import Display, stream_entry
from overplot.server.messages import RequestError

log = logging.getLogger(__name__)

EVERY = "*"  # ``--stream '*'`` (or none): every stream on the bus
DISCOVER_S = 2.0


class BusStreams:
    """The displays of ``names`` (``EVERY``: and of every stream found) on ``link``'s bus."""

    def __init__(
        self,
        link: BusLink,
        names: Sequence[str],
        *,
        report_dir: Path,
        announce: Callable[[str], None] = print,
    ) -> None:
        self.link = link
        self.every = EVERY in names
        self.report_dir = report_dir
        self.announce = announce
        self.displays: dict[str, Display] = {}
        self._running = False
        self.names = [name for name in names if name != EVERY]

    async def add(self, stream: str) -> Display:
        """The display of ``stream``, made the first time, listed (and started, if running)
        once it has taken the stream's history (``BusFollower.backfill``): no viewer is let
        in before."""
        if stream not in self.displays:
            display = follower_display(self.link, stream, self.report_dir)
            await follower_of(display).backfill()
            self.displays[stream] = display
            if self._running:
                start(display)
        return self.displays[stream]

    async def fill(self) -> None:
        """The displays of the streams named at start, each with its history."""
        for name in self.names:
            await self.add(name)

    async def discover(self) -> list[str]:
        """Add the streams on the bus not shown yet; their names (none while it is down)."""
        try:
            infos = await self.link.client.jetstream().streams_info()
        except (NatsError, TimeoutError) as exc:
            log.debug("bus: cannot list the streams: %s", exc)
            return []
        found = set()
        for info in infos:
            config = info.config
            if not config.name or not config.name.startswith(STREAM_PREFIX):
                continue
            for name in config.subjects or []:
                stream = stream_of(name)
                if stream is not None and stream_name(stream) == config.name:
                    found.add(stream)
        new = sorted(found - self.displays.keys())
        for stream in new:
            await self.add(stream)
            self.announce(f"bus: stream {stream} found")
        return new

    # -- display.DisplaySet --------------------------------------------------------------
    async def run(self) -> None:
        self._running = True
        for display in self.displays.values():
            start(display)
        try:
            while self.every:
                await self.discover()
                await asyncio.sleep(DISCOVER_S)
            await asyncio.Event().wait()  # until cancelled, as the app stops
        finally:
            self._running = False
            await asyncio.gather(*(stop(d) for d in self.displays.values()))

    def close(self) -> None:
        """Nothing to finish here: cancelling ``run`` stops every display."""

    def choose(self, name: str | None) -> Display:
        if name is None:
            if not self.displays:
                raise RequestError("no stream on the bus yet", status=503)
            return next(iter(self.displays.values()))
        display = self.displays.get(name)
        if display is None:
            known = ", ".join(self.displays) or "none yet"
            raise RequestError(f"no stream {name[:64]!r} here (streams: {known})", status=404)
        return display

    def listing(self) -> dict[str, Any]:
        return {
            "streams": [stream_entry(d) for d in self.displays.values()],
            "default": next(iter(self.displays), None),
        }


def serve_streams(
    *,
    url: str,
    streams: Sequence[str],
    host: str = "127.0.0.1",
    port: int = 8040,
    report_dir: Path = Path("out/reports"),
    announce: Callable[[str], None] = print,
) -> None:
    """Serve the displays of ``streams`` (``EVERY``: every stream) on the bus at ``url``
    until Ctrl-C.

    Raises
    ------
    BusError
        When the bus does not answer at start.
    OSError
        When the port is taken.
    """

    async def main() -> None:
        link = BusLink(url, name="overplot-display", announce=announce)
        await link.connect()
        displays = BusStreams(link, streams, report_dir=report_dir, announce=announce)
        await displays.fill()
        if displays.every:
            await displays.discover()
        which = "every stream" if displays.every else "streams " + ", ".join(displays.displays)
        shown = f"bus: {which} on {url}; the operator's token goes to each one's engine"
        await serve_until_stopped(link, build_app(displays), host, port, announce, shown)

    asyncio.run(main())
