"""The bus (DESIGN.md ``bus/``, docs/bus.md): the connection to NATS JetStream (``link``), the
names of its streams and subjects (``subjects``), and a stream's telemetry read back as frames
(``replay``). Below the server: it carries bytes and frames, never the engine or the display,
which live in ``server/bus_*.py``."""
