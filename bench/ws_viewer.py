"""Headless viewers for bench/bench_display.py (issue 17): websocket clients of a display
server that take every message as the page does (static/js/connection.js: the binary
message's UTF-8 decoded, parsed as JSON; an ``ack`` of the frames taken every
``ACK_EVERY`` frames, so the server's flow control treats them as it treats pages), and
record each frame's latency from its source stamp (the sender's wall clock) to decoded.
They draw nothing: what they load is the server and the network, not a browser.

Many viewers in one process, on one asyncio loop. Run as a child (``python ws_viewer.py
URL N``): it prints ``{"connected": N}`` once every viewer has taken ``READY_FRAMES`` frames,
then obeys one line of stdin at a time: ``reset`` (forget what was recorded), ``collect``
(print one JSON line: ``latency_ms``, every frame's since the reset, ``frames``, each
viewer's count, and ``reconnects``, in all); the end of stdin closes the viewers.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import socket
import sys
import time

from websockets.asyncio.client import ClientConnection, connect
from websockets.exceptions import ConnectionClosed

ACK_EVERY = 2  # frames, as connection.js's ACK_EVERY
RECONNECT_S = 0.5  # connection.js's first delay
READY_FRAMES = 40  # a viewer is up once it took its history and a second of frames after it


class Viewers:
    """``count`` viewers of ``url`` (``http://HOST:PORT/``), all recording into one list."""

    def __init__(self, url: str, count: int) -> None:
        self.address = "ws" + url.removeprefix("http").rstrip("/") + "/ws"
        self.count = count
        self.latency_ms: list[float] = []
        self.frames = [0] * count
        self.first = asyncio.Event()
        self._started = 0
        self.reconnects = 0  # links the server closed

    async def run(self, index: int) -> None:
        """One viewer; like the page, it connects again when the server closes its link."""
        taken = 0  # frame messages in all, for READY_FRAMES
        while True:
            with contextlib.suppress(ConnectionClosed, OSError):
                taken = await self._view(index, taken)
            self.reconnects += 1
            await asyncio.sleep(RECONNECT_S)

    async def _view(self, index: int, taken: int) -> int:
        # no pings of its own: a page sends none (the server's are answered)
        async with connect(self.address, max_size=None, compression=None,
                           ping_interval=None) as link:  # fmt: skip
            nodelay(link)
            acked = 0  # frame messages of this connection, for the acknowledgements
            async for data in link:
                text = data.decode() if isinstance(data, bytes) else data
                message = json.loads(text)
                if message.get("type") != "frame":
                    continue
                self.latency_ms.append(1000.0 * (time.time() - message["src"]))
                self.frames[index] += 1
                taken += 1
                if taken == READY_FRAMES:
                    self._started += 1
                    if self._started == self.count:
                        self.first.set()
                acked += 1
                if acked % ACK_EVERY == 0:
                    await link.send(f'{{"type":"ack","frames":{acked}}}')
        return taken

    def reset(self) -> None:
        self.latency_ms = []
        self.frames = [0] * self.count


def nodelay(link: ClientConnection) -> None:
    """No Nagle on the viewer's socket, as a browser's (an ack must not wait for TCP's)."""
    raw = link.transport.get_extra_info("socket")
    if raw is not None:
        raw.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)


async def main(url: str, count: int) -> None:
    viewers = Viewers(url, count)
    tasks = [asyncio.create_task(viewers.run(k)) for k in range(count)]
    waiting = asyncio.create_task(viewers.first.wait())
    done, _ = await asyncio.wait([waiting, *tasks], return_when=asyncio.FIRST_COMPLETED)
    if waiting not in done:  # a viewer ended before every one had a frame
        for task in done:
            task.result()
        raise RuntimeError("a viewer's connection closed before it was up")
    print(json.dumps({"connected": count}), flush=True)
    loop = asyncio.get_running_loop()
    while line := await loop.run_in_executor(None, sys.stdin.readline):
        if line.strip() == "reset":
            viewers.reset()
        elif line.strip() == "collect":
            got = {"latency_ms": viewers.latency_ms, "frames": viewers.frames,
                   "reconnects": viewers.reconnects}  # fmt: skip
            print(json.dumps(got), flush=True)
    for task in tasks:
        task.cancel()
    await asyncio.gather(*tasks, return_exceptions=True)


if __name__ == "__main__":
    asyncio.run(main(sys.argv[1], int(sys.argv[2])))
