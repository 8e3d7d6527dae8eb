"""The web display: ASGI app, websocket fan-out, operator controls, static front end.

- ``app``: ``create_app`` (routes, the operator's controls, the lifespan);
- ``display``: ``Display``, what the routes and the websocket share, and the status body;
- ``run``: ``serve`` (what ``overplot serve`` runs), ``DisplayServer``, ``ServerThread``,
  ``demo_bank``, ``resolve_operator_token``;
- ``live``: the comparison engine hosted in the server's event loop, fed by the data pool;
- ``messages``: every message on the wire, built and documented, and the input checks;
- ``status``: the engine's half of the status; ``telemetry_stats``: its telemetry half;
- ``printer``: the process that draws each maneuver's quick look and hard copy;
- ``naming``: the names of the recordings and the hard copies the display writes;
- ``fanout``: each message encoded once, each viewer's own latest-only slots;
- ``viewer_socket``: the viewers' websocket; ``reports``: the hard copies' folder;
- ``static/``: the page (plain JavaScript modules and uPlot, no bundler).

Nothing outside this package imports it but the command line.
"""
