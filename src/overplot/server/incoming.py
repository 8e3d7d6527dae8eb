"""What viewers and operators send in, checked before anything is done with it: a viewer's
websocket message (``client_message``: a ``ping`` or an ``ack``) and an operator's request
body (``body``: a JSON object of known fields of the right type). Each refusal is a
``messages.RequestError`` naming what was expected and what came."""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

from overplot.server.messages import RequestError

MAX_CLIENT_MESSAGE_BYTES = 1024
MAX_BODY_BYTES = 4096


def client_message(data: str | bytes) -> dict[str, Any]:
    """Check one message from a viewer (a ``ping`` or an ``ack``); returns it.

    Raises
    ------
    RequestError
        Naming what was expected and what came.
    """
    if len(data) > MAX_CLIENT_MESSAGE_BYTES:
        raise RequestError(
            f"message of {len(data)} bytes is longer than {MAX_CLIENT_MESSAGE_BYTES}"
        )
    message = _json_object(data, what="message")
    kind = message.get("type")
    if kind == "ack":
        _only(message, {"type", "frames"}, what="ack")
        frames = message.get("frames")
        if isinstance(frames, bool) or not isinstance(frames, int) or frames < 0:
            raise RequestError(f"ack frames must be a count (an integer >= 0), got {frames!r}")
        return message
    if kind != "ping":
        raise RequestError(f"unknown message type {kind!r}: expected 'ping' or 'ack'")
    _only(message, {"type", "id"}, what="ping")
    ident = message.get("id", 0)
    if isinstance(ident, bool) or not isinstance(ident, int):
        raise RequestError(f"ping id must be an integer, got {ident!r}")
    return message


def body(data: bytes, content_type: str | None, *, allowed: Mapping[str, type]) -> dict[str, Any]:
    """Check the JSON body of a control request: an object with only ``allowed`` keys, each of
    its type (an empty body counts as ``{}``).

    Raises
    ------
    RequestError
        415 for another content type, 413 for a body over ``MAX_BODY_BYTES``, 400 otherwise.
    """
    if len(data) > MAX_BODY_BYTES:
        raise RequestError(f"body of {len(data)} bytes is over {MAX_BODY_BYTES}", status=413)
    if not data.strip():
        return {}
    media = (content_type or "").split(";")[0].strip().lower()
    if media != "application/json":
        raise RequestError(
            f"expected Content-Type application/json, got {content_type!r}", status=415
        )
    parsed = _json_object(data, what="body")
    _only(parsed, set(allowed), what="body")
    for key, kind in allowed.items():
        if key not in parsed:
            continue
        value = parsed[key]
        wrong = isinstance(value, bool) or not isinstance(value, kind)
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            wrong = False
        if wrong:
            raise RequestError(f"{key!r} must be {kind.__name__}, got {value!r}")
    return parsed


def _json_object(data: str | bytes, *, what: str) -> dict[str, Any]:
    try:
        parsed = json.loads(data)
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise RequestError(f"{what} is not valid JSON: {exc}") from None
    except RecursionError:  # the parser's own limit: a body of a few kB can nest 2,000 deep
        raise RequestError(f"{what} is nested too deeply to be a request") from None
    if not isinstance(parsed, dict):
        raise RequestError(f"{what} must be a JSON object, got {type(parsed).__name__}")
    return parsed


def _only(message: Mapping[str, Any], keys: set[str], *, what: str) -> None:
    unknown = sorted(set(message) - keys)
    if unknown:
        raise RequestError(f"unknown field(s) {unknown} in {what}; expected {sorted(keys)}")
