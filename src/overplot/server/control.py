"""The operator's actions on the live session, one place for both ways they arrive: the HTTP
routes of ``app`` and the bus's control requests (``bus_engine``). ``ACTIONS`` gives each
action's body fields; ``allowed`` who may do it (the operator; a marker or a derived
channel, any engineer); ``perform`` does it and returns the answer's body."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from overplot.channels import STANDARD_CHANNELS
from overplot.server import messages
from overplot.server.display import is_engineer, is_operator
from overplot.server.live import LiveSession
from overplot.server.messages import RequestError

ACTIONS: dict[str, Mapping[str, type]] = {
    "initialize": {"window_s": float},
    "halt": {},
    "testpoint": {"name": str},
    "derived": {"name": str, "expression": str},
    "marker": {"t_s": float, "text": str},
}
TITLES = {
    "initialize": "initialize",
    "halt": "halt",
    "testpoint": "select test point",
    "derived": "define a derived channel",
    "marker": "drop a marker",
}
ENGINEER_ACTIONS = frozenset({"marker", "derived"})  # the others are the operator's alone
MAX_WINDOW_S = 5.0


def perform(live: LiveSession, action: str, parsed: Mapping[str, Any]) -> dict[str, Any]:
    """Do ``action`` (one of ``ACTIONS``) with its checked body ``parsed``.

    Raises
    ------
    RequestError
        For a body the action refuses, or what the session refuses (``LiveSession``).
    """
    if action == "initialize":
        window_s = float(parsed.get("window_s", 0.5))
        if not 0.0 <= window_s <= MAX_WINDOW_S:
            raise RequestError(f"window_s must be between 0 and {MAX_WINDOW_S} s, got {window_s}")
        trim = live.initialize(window_s=window_s)
        t_init = live.engine.session.t_init if live.engine else None
        return {
            "initialized": True,
            "t_init": t_init,
            "trim": {k: messages.number(v) for k, v in trim.items()},
        }
    if action == "halt":
        return {"halted": live.halt()}
    if action == "marker":
        if "text" not in parsed:
            raise RequestError("the body needs 'text', the marker's words")
        return {"marker": live.marker(parsed.get("t_s"), parsed["text"]).to_dict()}
    if action == "testpoint":
        if "name" not in parsed:
            raise RequestError("the body needs 'name', the test point to select")
        live.select(parsed["name"])
        return {"testpoint": parsed["name"], "initialized": False}
    if action == "derived":  # without an expression: remove it
        if "name" not in parsed:
            raise RequestError("the body needs 'name', the derived channel's (its unit stated)")
        live.derived.define(
            parsed["name"], parsed.get("expression"), {*STANDARD_CHANNELS, *live.channels}
        )
        return {"derived": live.derived.listing(), "channels": list(live.channels)}
    raise RequestError(f"unknown action {action!r}; expected one of {tuple(ACTIONS)}", status=404)


def allowed(action: str, token: str | None, operator_token: str, engineer_token: str) -> bool:
    """Whether ``token`` may do ``action``: the one rule, over HTTP and over the bus."""
    if action in ENGINEER_ACTIONS:
        return is_engineer(token, operator_token, engineer_token)
    return is_operator(token, operator_token)


def _role(action: str) -> str:
    return "engineer" if action in ENGINEER_ACTIONS else "operator"


def refusal(token: str | None, action: str = "") -> str:
    """Why a token was not the operator's (or, for ``action``, an engineer's), in the
    refusal's words."""
    role = _role(action)
    return f"no {role} token" if token is None else f"a wrong {role} token"


def refused(action: str, token: str | None) -> RequestError:
    """The refusal (403) of ``action`` asked without the operator's (or an engineer's)
    ``token``."""
    why = refusal(token, action)
    return RequestError(
        f"{TITLES[action]} needs the {_role(action)} token ({why} was given)", status=403
    )
