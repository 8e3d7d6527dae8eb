"""The roles' tokens: the operator's (the control actions) and the engineers' (markers; the
operator's counts as one too: ``display.is_engineer``), each from a flag, else its environment
variable, else generated and printed with the page's link that carries it."""

from __future__ import annotations

import os
import secrets
from collections.abc import Callable

TOKEN_ENV = "OVERPLOT_OPERATOR_TOKEN"
ENGINEER_TOKEN_ENV = "OVERPLOT_ENGINEER_TOKEN"


def resolve_operator_token(given: str | None = None, env: str = TOKEN_ENV) -> tuple[str, str]:
    """The operator token (or, with ``env`` ``ENGINEER_TOKEN_ENV``, the engineers') and where
    it came from: ``given`` (a flag), else the environment variable ``env``, else a new
    random one (``"generated"``)."""
    if given:
        return given, "flag"
    from_env = os.environ.get(env)
    if from_env:
        return from_env, env
    return secrets.token_urlsafe(12), "generated"


def announce_tokens(
    announce: Callable[[str], None], url: str, tokens: dict[str, tuple[str, str]]
) -> None:
    """The line of each role's token (``role: (token, origin)``): a generated one in full,
    with the page's link that carries it; another by where it came from."""
    for role, (token, origin) in tokens.items():
        if origin == "generated":
            announce(f"{role}: {url}?token={token} (token {token})")
        else:
            announce(f"{role} token: from {origin}")
