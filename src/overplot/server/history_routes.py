"""The routes of the maneuver history (``maneuver_history``): ``GET /api/maneuvers`` the
session's maneuvers, ``GET /api/maneuvers/{session}/{number}`` one read back from its
recording, for the page to draw beside the live view. A bus-fed display's engine records
elsewhere: it lists none."""

from __future__ import annotations

from starlette.requests import Request
from starlette.responses import JSONResponse, Response
from starlette.routing import Route

from overplot.server.display import display_of
from overplot.server.messages import RequestError


async def maneuvers(request: Request) -> Response:
    live = display_of(request).live  # None: a bus-fed display, whose engine is elsewhere
    return JSONResponse({"maneuvers": [] if live is None else live.maneuvers.listing()})


async def maneuver_frames(request: Request) -> Response:
    live = display_of(request).live
    if live is None:
        raise RequestError("the maneuvers are recorded by the engine, elsewhere", status=404)
    params = request.path_params
    data = live.maneuvers.frames(params["session"], params["number"])
    return Response(data, media_type="application/json")


ROUTES = [
    Route("/api/maneuvers", maneuvers),
    Route("/api/maneuvers/{session}/{number:int}", maneuver_frames),
]
