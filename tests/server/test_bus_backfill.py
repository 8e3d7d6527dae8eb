"""A display server started late answers its viewers only once it has taken the stream's
history (issue 17, docs/bus.md): the first viewer of a ``serve --bus`` started on a stream
that already holds ``viewer_feed.HISTORY_S`` of frames is sent all of them, not the part
its follower had taken when the viewer came (a blank chart: the rest would come as live
frames, of which a viewer's queue keeps the last few).

The stream is filled by a JetStream client of the test's own, as the engine publishes (one
``session``, then a full ring of ``frame`` messages), so the display has thousands of
messages to take at start: before the fix its first viewer, connected as soon as the port
was announced, got a fraction of them.
"""

from __future__ import annotations

import asyncio
import json
from pathlib import Path

import nats
from websockets.sync.client import connect

from bus_helpers import start_display, start_nats
from overplot.bus.subjects import subject
from overplot.server import messages
from overplot.server.bus_engine import ensure_stream
from overplot.server.viewer_feed import FRAME_PERIOD_S, HISTORY_S

STREAM = "late"
FRAMES = round(HISTORY_S / FRAME_PERIOD_S)  # a full ring: what a late page's windows show


def frame(i: int) -> bytes:
    t_s = i * FRAME_PERIOD_S
    return messages.encode(
        messages.frame_object(
            t_s=t_s,
            src_s=t_s,
            initialized=False,
            maneuver=0,
            bridged=False,
            flight=[float(i)],
            pred={},
            w=[],
        )
    )


def fill(url: str) -> list[bytes]:
    """The stream made and filled: a session, then ``FRAMES`` frames; the frames sent."""
    session = messages.encode(
        messages.session(
            epoch=1, compared=None, channels=("q_dps",), testpoints=[], dt_s=FRAME_PERIOD_S, trim={}
        )
    )
    sent = [frame(i) for i in range(FRAMES)]

    async def publish() -> None:
        client = await nats.connect(url)
        try:
            await ensure_stream(client, STREAM, 300.0)
            js = client.jetstream()
            await js.publish(subject(STREAM, "session"), session)
            for data in sent:
                await client.publish(subject(STREAM, "frames"), data)
            await client.flush()
        finally:
            await client.close()

    asyncio.run(publish())
    return sent


def test_a_late_displays_first_viewer_gets_the_whole_history(tmp_path: Path) -> None:
    url, server = start_nats(tmp_path)
    try:
        sent = fill(url)
        display, address = start_display(url, STREAM, tmp_path / "display.stderr")
        try:
            with connect(address.replace("http", "ws") + "ws") as socket_:
                first = [socket_.recv(timeout=10) for _ in range(2)]
        finally:
            display.stop()
    finally:
        server.stop()
    assert [json.loads(m)["type"] for m in first] == ["session", "history"]
    assert first[1] == messages.history(sent)  # every frame, the engine's bytes, in order
