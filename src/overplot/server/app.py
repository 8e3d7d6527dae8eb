"""The ASGI app of the control-room display (Starlette): the page, the viewers' websocket, the
status, and the operator's controls.

Anyone who can reach the server can watch. The control actions (``POST /api/initialize``,
``/api/halt``, ``/api/testpoint``) need the operator token in the ``X-Operator-Token``
header; without it they are refused (403) and the refusal is logged. Every body is checked
(JSON object, known fields of the right type, at most ``incoming.MAX_BODY_BYTES``) and a
refused request gets ``{"error": "<one line>"}``; the server goes on.

Routes:

- ``GET /`` the page; ``GET /static/...`` its scripts, styles and uPlot; ``GET /palette.css``
  and ``GET /api/channels``, what the page reads besides the session (``page_routes``);
- ``GET /api/status`` (DESIGN.md, "The server's status"), ``GET /api/session``,
  ``GET /api/testpoints``, ``GET /api/operator`` (is my token valid?);
- ``POST /api/initialize`` (``{"window_s": s}`` optional), ``POST /api/halt``,
  ``POST /api/testpoint`` (``{"name": "..."}``); ``POST /api/derived`` (``{"name":
  "nz_minus_1_g", "expression": "nz_g - 1"}``; without ``expression`` it is removed) and
  ``POST /api/marker`` (``{"t_s": s, "text": "..."}``, ``t_s`` optional: now), which an
  engineer's token does too (``control.allowed``);
- ``GET /api/maneuvers`` the session's maneuvers, and ``GET /api/maneuvers/{session}/{n}``
  one read back from its recording; ``GET /api/reports`` the hard copies, and
  ``GET /reports/{name}`` one (a PDF of the report folder, nothing else) (``history_routes``);
- ``WS /ws`` the viewers' stream (see ``messages``);
- ``GET /api/streams`` the streams this server shows (``display.stream_entry``): one, or of
  several (``bus_streams``) each, where every route above takes ``?stream=NAME``.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
from collections.abc import AsyncIterator
from pathlib import Path
from typing import Any, Unpack

from starlette.applications import Starlette
from starlette.datastructures import MutableHeaders
from starlette.middleware import Middleware
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, Response
from starlette.routing import Mount, Route, WebSocketRoute
from starlette.staticfiles import StaticFiles
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from overplot.bank.bank import ModelBank
from overplot.errors import OverplotError
from overplot.pool import DataPool
from overplot.server import incoming, messages
from overplot.server.control import ACTIONS, TITLES, allowed, perform, refusal, refused
from overplot.server.display import Display, DisplaySet, display_of, stream_entry
from overplot.server.fanout import Broadcaster
from overplot.server.history_routes import ROUTES as HISTORY_ROUTES
from overplot.server.live import LiveSession
from overplot.server.live_options import LiveOptions
from overplot.server.messages import RequestError
from overplot.server.page_routes import ROUTES as PAGE_ROUTES
from overplot.server.telemetry_stats import TelemetryStats
from overplot.server.viewer_socket import viewer_socket
from overplot.telemetry.frame import Frame

log = logging.getLogger(__name__)

STATIC_DIR = Path(__file__).parent / "static"
UPLOT_FILES = ("vendor/uPlot.iife.min.js", "vendor/uPlot.min.css")
TOKEN_HEADER = "x-operator-token"
MIN_TOKEN_CHARS = 8
SECURITY_HEADERS = {
    "x-content-type-options": "nosniff",
    "referrer-policy": "no-referrer",
    "x-frame-options": "DENY",
    "cache-control": "no-cache",
    "content-security-policy": (
        "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' data:; "
        "connect-src 'self'; object-src 'none'; base-uri 'none'; frame-ancestors 'none'"
    ),
}


class DisplayConfigError(OverplotError, ValueError):
    """The display cannot be set up as asked (the message says what to change)."""


def create_app(
    *,
    bank: ModelBank,
    frames: DataPool[Frame],
    operator_token: str,
    report_dir: Path,
    engineer_token: str = "",
    hard_copies: bool = True,
    status_interval_s: float = 0.25,
    **options: Unpack[LiveOptions],
) -> Starlette:
    """The display's ASGI app, fed by ``frames`` (topic ``flight``).

    The engine runs in the server's event loop from startup to shutdown (the app's
    lifespan): run it with uvicorn (``run.serve`` or ``run.DisplayServer``), or any ASGI
    server that runs the lifespan.

    Parameters
    ----------
    bank
        The model bank whose test points the operator selects from.
    frames
        The data pool the telemetry arrives in (the UDP receivers, the simulator, a replay).
    operator_token
        The secret the control actions need (at least 8 characters).
    engineer_token
        The engineers' secret (markers; the operator's counts too); "": the operator alone.
    report_dir
        Where the maneuvers' hard copies (``*.pdf``) are; the only folder files are served
        from.
    hard_copies
        Write each maneuver's hard copy (PDF) into ``report_dir`` as it ends.
    status_interval_s
        How often the status is pushed to the viewers, s.
    options
        The live session's (``live.LiveOptions``): ``testpoint`` to select at start (None:
        the operator selects), ``auto_initialize`` when the aircraft is seen trimmed,
        ``record_dir`` to record every selected test point's session in, ``make_session``
        (default: the linear models and the nonlinear prediction where the aircraft has one),
        ``on_maneuver`` also called with each maneuver as it ends (in the event loop: it must
        not block).

    Raises
    ------
    FileNotFoundError
        When the front end's uPlot files were not built into the package (``make uplot``).
    DisplayConfigError
        For a token shorter than 8 characters.
    RequestError
        For a ``testpoint`` the bank does not have.
    """
    missing = [f for f in UPLOT_FILES if not (STATIC_DIR / f).is_file()]
    if missing:
        raise FileNotFoundError(
            f"the display's uPlot files {missing} are not in {STATIC_DIR}: run 'make uplot' "
            "(npm ci, then the copy into the package)"
        )
    for role, secret in (("operator", operator_token), ("engineer", engineer_token)):
        if len(secret) < MIN_TOKEN_CHARS and (secret or role == "operator"):
            raise DisplayConfigError(
                f"the {role} token must have at least {MIN_TOKEN_CHARS} characters"
            )
    viewers = Broadcaster()
    stats = TelemetryStats()
    live = LiveSession(
        bank=bank,
        frames=frames,
        viewers=viewers,
        stats=stats,
        report_dir=Path(report_dir) if hard_copies else None,
        **options,
    )
    display = Display(
        bank=bank,
        pool=frames,
        host=live,
        live=live,
        remote=None,
        viewers=viewers,
        stats=stats,
        report_dir=Path(report_dir),
        operator_token=operator_token,
        status_interval_s=status_interval_s,
        engineer_token=engineer_token,
    )
    return build_app(display)


def build_app(display: Display | DisplaySet) -> Starlette:
    """The routes and the lifespan of ``display`` (or of a set of them, each a stream): its
    host runs from startup to shutdown."""
    routes = [
        Route("/", index),
        Route("/api/status", status),
        Route("/api/streams", streams),
        Route("/api/session", session),
        Route("/api/testpoints", testpoints),
        Route("/api/operator", operator),
        Route("/api/initialize", initialize, methods=["POST"]),
        Route("/api/halt", halt, methods=["POST"]),
        Route("/api/testpoint", select_testpoint, methods=["POST"]),
        Route("/api/derived", define_derived, methods=["POST"]),
        Route("/api/marker", marker, methods=["POST"]),
        *HISTORY_ROUTES,
        WebSocketRoute("/ws", viewer_socket),
        *PAGE_ROUTES,
        Mount("/static", StaticFiles(directory=STATIC_DIR), name="static"),
    ]

    @contextlib.asynccontextmanager
    async def lifespan(app: Starlette) -> AsyncIterator[None]:
        if isinstance(display, Display):
            start(display)
            try:
                yield
            finally:
                await stop(display)
            return
        task = asyncio.create_task(display.run(), name="overplot-streams")
        try:
            yield
        finally:
            display.close()
            task.cancel()
            await asyncio.gather(task, return_exceptions=True)

    app = Starlette(
        routes=routes,
        middleware=[Middleware(SecurityHeaders)],
        lifespan=lifespan,
        exception_handlers={RequestError: _refused},  # type: ignore[dict-item]
    )
    if isinstance(display, Display):
        app.state.display = display
    else:
        app.state.streams = display
    return app


def start(display: Display) -> None:
    """Run ``display``'s host, and push its status to its viewers, until ``stop``."""
    display._tasks = [
        asyncio.create_task(display.host.run(), name="overplot-engine"),
        asyncio.create_task(_push_status(display), name="overplot-status"),
    ]


async def stop(display: Display) -> None:
    """Close ``display``'s host and end what ``start`` ran."""
    display.host.close()
    for task in display._tasks:
        task.cancel()
    await asyncio.gather(*display._tasks, return_exceptions=True)


class SecurityHeaders:
    """Adds ``SECURITY_HEADERS`` to every HTTP response (those it does not set itself)."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return

        async def send_with_headers(message: Message) -> None:
            if message["type"] == "http.response.start":
                headers = MutableHeaders(scope=message)
                for name, value in SECURITY_HEADERS.items():
                    headers.setdefault(name, value)
            await send(message)

        await self.app(scope, receive, send_with_headers)


async def _refused(request: Request, exc: RequestError) -> Response:
    return JSONResponse({"error": str(exc)}, status_code=exc.status)


async def _push_status(display: Display) -> None:
    while True:
        await asyncio.sleep(display.status_interval_s)
        if len(display.viewers):
            display.viewers.state("status", messages.status(display.status()))


# -- pages and reading --------------------------------------------------------------------
async def index(request: Request) -> Response:
    return FileResponse(STATIC_DIR / "index.html", media_type="text/html")


async def status(request: Request) -> Response:
    return JSONResponse(display_of(request).status())


async def streams(request: Request) -> Response:
    several: DisplaySet | None = getattr(request.app.state, "streams", None)
    if several is not None:
        return JSONResponse(several.listing())
    entry = stream_entry(display_of(request))
    return JSONResponse({"streams": [entry], "default": entry["stream"]})


async def session(request: Request) -> Response:
    return JSONResponse(display_of(request).host.description())


async def testpoints(request: Request) -> Response:
    display = display_of(request)
    bank = display.bank
    if bank is None:  # the engine's bank, elsewhere: the names its session message gives
        names = display.host.description().get("testpoints", [])
        points = [{"name": n, "aircraft": None, "condition": {}, "axes": []} for n in names]
        return JSONResponse({"testpoints": points})
    seen: dict[str, dict[str, Any]] = {}
    for entry in bank.entries:
        point = seen.setdefault(
            entry["testpoint"],
            {
                "name": entry["testpoint"],
                "aircraft": entry.get("aircraft"),
                "condition": entry.get("condition", {}),
                "axes": [],
            },
        )
        point["axes"].append(entry["axis"])
    return JSONResponse({"testpoints": list(seen.values())})


async def operator(request: Request) -> Response:
    display = display_of(request)
    token = request.headers.get(TOKEN_HEADER)
    if display.remote is not None:
        return JSONResponse(await display.remote.request("operator", {}, token))
    return JSONResponse(
        {"operator": display.is_operator(token), "engineer": display.is_engineer(token)}
    )


# -- the operator's actions ---------------------------------------------------------------
async def _act(request: Request, action: str) -> Response:
    """Authorize, read and check the body of one control action, and do it: here, or at the
    engine over the bus, which authorizes it there by the same rule."""
    display = display_of(request)
    peer = f"{request.client.host}:{request.client.port}" if request.client else "?"
    token = request.headers.get(TOKEN_HEADER)
    title = TITLES[action]
    if display.remote is None and not allowed(
        action, token, display.operator_token, display.engineer_token
    ):
        display.refused_actions += 1
        log.warning("display: refused %s from %s: %s", title, peer, refusal(token, action))
        raise refused(action, token)
    data = await _read_body(request)
    parsed = incoming.body(data, request.headers.get("content-type"), allowed=ACTIONS[action])
    if display.remote is not None:
        try:
            return JSONResponse(await display.remote.request(action, parsed, token))
        except RequestError as exc:
            if exc.status == 403:
                display.refused_actions += 1
                log.warning("display: the engine refused %s from %s: %s", title, peer, exc)
            raise
    assert display.live is not None
    log.info("display: %s at %s %s", title, peer, parsed or "")
    return JSONResponse(perform(display.live, action, parsed))


async def _read_body(request: Request) -> bytes:
    declared = request.headers.get("content-length")
    if declared is not None and (not declared.isdigit() or int(declared) > incoming.MAX_BODY_BYTES):
        raise RequestError(
            f"body of {declared[:20]} bytes is over {incoming.MAX_BODY_BYTES}", status=413
        )
    chunks = []
    size = 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > incoming.MAX_BODY_BYTES:
            raise RequestError(f"body is over {incoming.MAX_BODY_BYTES} bytes", status=413)
        chunks.append(chunk)
    return b"".join(chunks)


async def initialize(request: Request) -> Response:
    return await _act(request, "initialize")


async def halt(request: Request) -> Response:
    return await _act(request, "halt")


async def select_testpoint(request: Request) -> Response:
    return await _act(request, "testpoint")


async def define_derived(request: Request) -> Response:
    return await _act(request, "derived")


async def marker(request: Request) -> Response:
    return await _act(request, "marker")
