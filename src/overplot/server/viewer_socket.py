"""The viewers' websocket (``WS /ws``): one sender task per viewer, fed by its own slots in
the fan-out; what a viewer sends in (``ping``, ``ack``) is checked and answered, and anything
else gets an ``error`` message while the connection goes on. ``/ws?stream=NAME`` chooses the
stream of a server that has several (``bus_streams``)."""

from __future__ import annotations

import asyncio
import logging
import time

from starlette.websockets import WebSocket, WebSocketDisconnect

from overplot.server import incoming, messages
from overplot.server.display import display_of
from overplot.server.fanout import Viewer
from overplot.server.messages import RequestError

log = logging.getLogger(__name__)

LOGGED_BAD_MESSAGES = 5  # per viewer; the rest are only counted
NO_SUCH_STREAM = 4404  # the close code (an application's: 4000 to 4999)


async def viewer_socket(websocket: WebSocket) -> None:
    """One viewer: its own sender task; what it sends in is checked and answered."""
    await websocket.accept()
    try:
        display = display_of(websocket)
    except RequestError as exc:  # ?stream= of a stream this server does not have (yet)
        await websocket.send_bytes(messages.error(str(exc)))
        await websocket.close(code=NO_SUCH_STREAM)
        return
    client = websocket.client
    peer = f"{client.host}:{client.port}" if client else "?"
    viewer = display.viewers.join(peer=peer, history=display.host.history())
    viewer.offer_state("status", messages.status(display.status()))
    sender = asyncio.create_task(_send_loop(websocket, viewer), name=f"overplot-viewer-{peer}")
    log.info("display: viewer %s joined (%d watching)", peer, len(display.viewers))
    bad = 0
    try:
        while True:
            message = await websocket.receive()
            if message["type"] == "websocket.disconnect":
                break
            data = message.get("text")
            if data is None:
                data = message.get("bytes") or b""
            try:
                ping = incoming.client_message(data)
                if ping["type"] == "ack":
                    viewer.ack(ping["frames"])
                    continue
            except (RequestError, ValueError) as exc:
                bad += 1
                display.bad_messages += 1
                if bad <= LOGGED_BAD_MESSAGES:
                    log.warning("display: viewer %s sent a bad message: %s", peer, exc)
                viewer.offer_reply(messages.error(str(exc)))
                continue
            viewer.offer_reply(messages.pong(ping.get("id", 0), server_time_s=time.time()))
    except WebSocketDisconnect:
        pass
    finally:
        display.viewers.leave(viewer)
        sender.cancel()
        await asyncio.gather(sender, return_exceptions=True)
        log.info("display: viewer %s left (%d watching)", peer, len(display.viewers))


async def _send_loop(websocket: WebSocket, viewer: Viewer) -> None:
    try:
        while True:
            for data in await viewer.next_batch():
                await websocket.send_bytes(data)
    except (WebSocketDisconnect, RuntimeError, OSError):
        return  # the viewer went away; the receive loop sees it too
