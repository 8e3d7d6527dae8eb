"""The display's computed columns, evaluated once per frame on the server and sent to every
viewer as columns like any other: the derived channels the operator defined (``derived``),
and each limited surface's rate (``elevator_dps``, the session's display rate of
``compare.rates``), the surface-rate panels' channel.

A derived channel is evaluated over the absolute values of the frame (or of the tick) and,
once initialized, shown less its value at the trim, as every other channel is: a linear one
(``nz_g - 1``) shows the same perturbation as the channel it reads, a product
(``q_dps * vt_fps / 1843``) the perturbation of the product.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Mapping, Sequence
from typing import Any

from overplot.channels import surface_rate
from overplot.derived import Derived, DerivedError, parse
from overplot.server.channel_catalog import TITLES
from overplot.server.messages import RequestError

MAX_DERIVED = 16


class DerivedColumns:
    """The derived channels of a display, in the order they were defined."""

    def __init__(self, on_change: Callable[[], None] = lambda: None) -> None:
        self._on_change = on_change  # the columns changed: a new session for the viewers
        self._derived: dict[str, Derived] = {}
        self._surfaces: Sequence[str] = ()
        self._trim_of: Mapping[str, float] | None = None
        self._trim: dict[str, float] = {}

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self._derived)

    def listing(self) -> list[dict[str, str]]:
        """Each derived channel's name and expression (the session message's ``derived``)."""
        return [d.as_dict() for d in self._derived.values()]

    def define(self, name: str, expression: str | None, channels: Collection[str]) -> None:
        """Add or replace the derived channel ``name`` over the known ``channels``; without
        an ``expression``, remove it.

        Raises
        ------
        RequestError
            400 with the checker's one line (``derived.parse``); 404 for removing a
            derived channel that is not there; 409 past ``MAX_DERIVED``.
        """
        if expression is None:
            if self._derived.pop(name, None) is None:
                raise RequestError(f"no derived channel {name!r}", status=404)
        else:
            if name not in self._derived and len(self._derived) >= MAX_DERIVED:
                raise RequestError(f"at most {MAX_DERIVED} derived channels", status=409)
            try:  # over the measured channels only: no derived channel reads another
                self._derived[name] = parse(name, expression, set(channels) - set(self._derived))
            except DerivedError as exc:
                raise RequestError(str(exc)) from None
        self._trim_of = None
        self._on_change()

    def columns(self, surfaces: Sequence[str]) -> tuple[str, ...]:
        """The computed columns, after the measured ones: the rates of the ``surfaces``
        whose rates the session estimates, then the derived channels."""
        self._surfaces = surfaces
        return (*rate_columns(surfaces), *self._derived)

    def session_fields(self, trim: Mapping[str, float]) -> dict[str, Any]:
        """What the session message says of the last ``columns`` (``messages.session``'s
        ``titles``, ``derived`` and ``trim``): a derived channel is titled by its expression,
        and its value at the ``trim`` is its trim; a rate has none (it is shown absolute)."""
        titles = rate_columns(self._surfaces) | {n: d.expression for n, d in self._derived.items()}
        self.values(trim, trim)  # the derived channels' trim, once
        derived_trim = self._trim if trim else {}
        return {"titles": titles, "derived": self.listing(), "trim": {**trim, **derived_trim}}

    def row(
        self,
        absolute: Mapping[str, float],
        trim: Mapping[str, float],
        rates_dps: Mapping[str, float],
    ) -> dict[str, float]:
        """The computed columns' values: the surfaces' rates of a tick (``rates_dps`` by
        surface, absolute: a rate limit is), then the derived channels (``values``)."""
        rated = rates(rates_dps)
        return rated | self.values({**absolute, **rated}, trim)

    def values(self, absolute: Mapping[str, float], trim: Mapping[str, float]) -> dict[str, float]:
        """The derived channels over ``absolute``, less their values at ``trim`` when there
        is one (empty before initialize)."""
        if not self._derived:
            return {}
        if trim is not self._trim_of:  # a new trim (or a new definition): its values once
            self._trim_of = trim
            self._trim = {n: float(d.evaluate(trim)) for n, d in self._derived.items()}
        out = {}
        for name, derived in self._derived.items():
            value = float(derived.evaluate(absolute))
            out[name] = value - self._trim[name] if trim else value
        return out


def rates(rates_dps: Mapping[str, float]) -> dict[str, float]:
    """A tick's surface rates (``PairedFrame.rates_dps``, by surface) as their columns."""
    return {surface_rate(s): v for s, v in rates_dps.items()}


def rate_columns(surfaces: Sequence[str]) -> dict[str, str]:
    """The rate columns of the ``surfaces`` whose rates the session estimates, with their
    titles."""
    return {surface_rate(s): f"{TITLES.get(s, s)} rate" for s in surfaces}
