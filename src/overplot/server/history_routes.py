"""The routes of the maneuver history (``maneuver_history``) and the hard copies:
``GET /api/maneuvers`` the session's maneuvers, ``GET /api/maneuvers/{session}/{number}``
one read back from its recording, for the page to draw beside the live view;
``GET /api/reports`` the hard copies and ``GET /reports/{name}`` one of them (a PDF of the
report folder, nothing else). A bus-fed display's engine records elsewhere: the display
lists what the engine published, asks it for a maneuver's traces and serves the hard copies
from the stream's bucket (``bus_maneuvers``)."""

from __future__ import annotations

from typing import Any

from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, Response
from starlette.routing import Route

from overplot.server.bus_maneuvers import RemoteHistory, RemoteReports
from overplot.server.display import display_of
from overplot.server.messages import RequestError
from overplot.server.reports import list_reports, report_path


async def maneuvers(request: Request) -> Response:
    display = display_of(request)
    if display.live is not None:
        return JSONResponse({"maneuvers": display.live.maneuvers.listing()})
    remote = display.remote  # a bus-fed display: the engine's listing, as it published it
    listed: list[dict[str, Any]] = (
        remote.maneuver_listing() if isinstance(remote, RemoteHistory) else []
    )
    return JSONResponse({"maneuvers": listed})


async def maneuver_frames(request: Request) -> Response:
    display = display_of(request)
    session, number = request.path_params["session"], request.path_params["number"]
    if display.live is not None:
        data = display.live.maneuvers.frames(session, number)
    elif isinstance(display.remote, RemoteHistory):
        data = await display.remote.maneuver_frames(session, number)
    else:
        raise RequestError("the maneuvers are recorded by the engine, elsewhere", status=404)
    return Response(data, media_type="application/json")


async def reports(request: Request) -> Response:
    """``{"reports": [...], "printing": bool}``: ``printing`` false when the engine prints no
    hard copies (``--no-reports``), and then none is listed: the page says so."""
    display = display_of(request)
    if isinstance(display.remote, RemoteReports):  # a bus-fed display: the engine's bucket
        printing = display.remote.printing()
        listed = await display.remote.report_listing() if printing else []
    else:
        printing = display.live is None or display.live.report_dir is not None
        listed = list_reports(display.report_dir) if printing else []
    return JSONResponse({"reports": listed, "printing": printing})


async def hard_copy(request: Request) -> Response:
    display, name = display_of(request), request.path_params["name"]
    if isinstance(display.remote, RemoteReports):
        return Response(await display.remote.report(name), media_type="application/pdf")
    return FileResponse(report_path(display.report_dir, name), media_type="application/pdf")


ROUTES = [
    Route("/api/maneuvers", maneuvers),
    Route("/api/maneuvers/{session}/{number:int}", maneuver_frames),
    Route("/api/reports", reports),
    Route("/reports/{name}", hard_copy),
]
