"""A reopened maneuver's view over the bus in parts (issue 17, docs/bus.md): a view larger
than a NATS message may be (nats-server's ``max_payload``, 1 MB by default: a maneuver of
~40 s at 40 Hz) goes as parts of ``bus_maneuvers.PART_BYTES``, each asked for by the display,
so a display reopens any maneuver the recording holds.

With a real ``nats-server``: the engine's answers (``ManeuverAnswers``) on the query subject,
the display's follower asking (``BusFollower.maneuver_frames``), a view three times the
server's ``max_payload``, which one message could not carry.
"""

from __future__ import annotations

import asyncio
import json
from pathlib import Path

import pytest
from nats.aio.msg import Msg
from nats.errors import MaxPayloadError

from bus_helpers import start_nats
from overplot.bus.link import BusLink
from overplot.bus.subjects import query_subject
from overplot.server.bus_display import BusFollower
from overplot.server.bus_maneuvers import MANEUVER, PARTS, STATUS, ManeuverAnswers
from overplot.server.fanout import Broadcaster
from overplot.server.maneuver_history import ManeuverHistory
from overplot.server.messages import RequestError


class Recorded(ManeuverHistory):
    """A history whose one maneuver's view is ``view`` (and counts how often it is read)."""

    def __init__(self, view: bytes) -> None:
        super().__init__(Path("."))
        self.view = view
        self.reads = 0

    def frames(self, session: str, maneuver: int) -> bytes:
        if (session, maneuver) != ("s", 1):
            raise RequestError(f"no recorded maneuver {maneuver}", status=404)
        self.reads += 1
        return self.view


def view_of(size: int) -> bytes:
    """A view's bytes: JSON, ``size`` long, no two parts alike."""
    body = json.dumps([i % 9973 for i in range(size // 5)]).encode()
    return (body + b" " * size)[:size]


def test_a_a_view_goes_in_parts_each_under_the_part_size() -> None:
    view = view_of(1_300_000)
    answers = ManeuverAnswers(Recorded(view), part_bytes=500_000)
    got = []
    for part in range(3):
        data, headers = answers.answer(
            json.dumps({"session": "s", "number": 1, "part": part}).encode()
        )
        assert headers == {STATUS: "200", PARTS: "3"} and len(data) <= 500_000
        got.append(data)
    assert b"".join(got) == view
    assert answers.history.reads == 1  # type: ignore[attr-defined]  # read once, not per part
    data, headers = answers.answer(b'{"session": "s", "number": 1, "part": 3}')
    assert headers[STATUS] == "404" and b"no part 3" in data
    data, headers = answers.answer(b'{"session": "s", "number": 2}')
    assert headers[STATUS] == "404"
    assert answers.answer(b"not json")[1][STATUS] == "400"


def test_b_a_display_reopens_a_view_larger_than_a_nats_message(tmp_path: Path) -> None:
    url, server = start_nats(tmp_path)

    async def reopen() -> tuple[bytes, bytes, int]:
        link = BusLink(url, name="test-parts", announce=lambda _line: None)
        client = await link.connect()
        try:
            view = view_of(3 * client.max_payload)
            answers = ManeuverAnswers(Recorded(view))

            async def respond(msg: Msg) -> None:
                await answers.respond(client, msg)

            await client.subscribe(query_subject("demo", MANEUVER), cb=respond)
            with pytest.raises(MaxPayloadError):  # the view whole: more than a message holds
                await client.publish("overplot.demo.whole", view)
            follower = BusFollower(link, "demo", Broadcaster())
            return view, await follower.maneuver_frames("s", 1), client.max_payload
        finally:
            await link.close()

    try:
        view, got, max_payload = asyncio.run(reopen())
    finally:
        server.stop()
    assert len(view) > max_payload and got == view
