"""The engine's half of the status (DESIGN.md, "The server's status"): the telemetry counters
with the engine's own refusals, the test point, whether and when it was initialized, the
maneuver and the engine's counters. ``display.Display.status`` adds the viewers' half."""

from __future__ import annotations

from typing import Any

from overplot.compare.maneuver import ManeuverState
from overplot.compare.replay import Engine
from overplot.server.telemetry_stats import TelemetryStats


def engine_status(
    engine: Engine | None, *, stats: TelemetryStats, subscription_lost: int, internal_errors: int
) -> dict[str, Any]:
    """The engine's half of the status (``engine`` None: no test point selected).

    Parameters
    ----------
    stats
        The telemetry counters.
    subscription_lost
        Frames the display's pool subscription lost because the engine fell behind.
    internal_errors
        Frames whose processing raised.
    """
    telemetry = stats.snapshot(
        subscription_lost=subscription_lost,
        engine_rejected=engine.session.counters.rejected if engine else {},
    )
    out: dict[str, Any] = {"telemetry": telemetry, "internal_errors": internal_errors}
    if engine is None:
        out |= {
            "testpoint": None,
            "initialized": False,
            "t_init": None,
            "maneuver": {"number": 0, "state": ManeuverState.IDLE.value, "count": 0},
            "engine": None,
        }
        return out
    session = engine.session
    tracker = session.maneuvers
    current = tracker.current
    out |= {
        "testpoint": session.testpoint,
        "initialized": session.t_init is not None,
        "t_init": session.t_init,
        "maneuver": {
            "number": current.number if current is not None else tracker.count,
            "state": tracker.state.value,
            "count": tracker.count,
        },
        "engine": {
            "frames": session.counters.frames,
            "paired": session.counters.paired,
            "events": len(session.events),
        },
    }
    return out
