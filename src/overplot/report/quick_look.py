"""A maneuver's quick look as data: the mode per source on the s-plane (with the fit's
uncertainty) and the identified derivatives against the card's values. The hard copy's page
(``quicklook_page``), the page's ``quicklook`` message (``as_message``) and the text lines
(``lines``) are all drawn from this one record.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from overplot.analysis.modes import ModeEstimate


@dataclass(frozen=True)
class ModeRow:
    """One source's mode: frequency and damping with their standard deviations (None where
    the method gives none), and its upper pole ``re + j im`` on the s-plane with the same
    uncertainty carried to it to first order (correlation left out)."""

    source: str
    wn_radps: float
    zeta: float
    wn_sigma_radps: float | None
    zeta_sigma: float | None
    method: str
    quality: float
    re_radps: float
    im_radps: float
    re_sigma_radps: float | None
    im_sigma_radps: float | None
    roll_pole_radps: float | None  # the fit's real pole (the roll mode), where it had one

    @classmethod
    def of(cls, source: str, mode: ModeEstimate) -> ModeRow:
        wn, zeta = mode.wn_radps, mode.zeta
        root = math.sqrt(max(0.0, 1.0 - zeta**2))
        re_sigma = im_sigma = None
        if mode.wn_sigma_radps is not None and mode.zeta_sigma is not None:
            sw, sz = mode.wn_sigma_radps, mode.zeta_sigma
            # re = -zeta wn, im = wn sqrt(1 - zeta^2); an overdamped pair has im 0.
            re_sigma = math.hypot(zeta * sw, wn * sz)
            im_sigma = math.hypot(root * sw, wn * zeta / root * sz) if root > 0 else 0.0
        return cls(source, wn, zeta, mode.wn_sigma_radps, mode.zeta_sigma, mode.method,
                   mode.quality, -zeta * wn, wn * root, re_sigma, im_sigma,
                   mode.pole_radps)  # fmt: skip


@dataclass(frozen=True)
class DerivativeRow:
    """One identified derivative: the card's value, the estimate and its 2-sigma bound."""

    name: str
    card: float
    estimate: float
    bound_2sigma: float
    moved: bool


@dataclass
class QuickLook:
    """What the quick look found of one maneuver. ``modes_note`` says why there are no modes
    (empty when there are); ``identified`` is False with ``identification_note`` saying why
    when no identification was run for the maneuver."""

    axis: str
    input: str = ""
    channel: str = ""
    modes: list[ModeRow] = field(default_factory=list)
    modes_note: str = ""
    identified: bool = False
    identification_note: str = ""
    derivatives: list[DerivativeRow] = field(default_factory=list)
    identification_verdict: str = ""

    def as_message(self) -> dict[str, Any]:
        """The fields of the ``quicklook`` message (server/messages.py) this record fills."""
        return {
            "axis": self.axis,
            "input": self.input,
            "channel": self.channel,
            "modes": [vars(m) for m in self.modes],
            "modes_note": self.modes_note,
            "identification": {
                "identified": self.identified,
                "note": self.identification_note,
                "derivatives": [vars(d) for d in self.derivatives],
                "verdict": self.identification_verdict,
            },
        }

    def lines(self) -> list[str]:
        """The quick look as text (the page's fallback and the record's summary)."""
        lines = [
            f"Quick look: {self.axis.replace('_', ' ')} mode (a second-order fit over the maneuver)"
        ]
        if self.modes:
            lines.append(f"  input {self.input}, response {self.channel}")
        else:
            lines.append(f"  no estimate: {self.modes_note}")
        for m in self.modes:
            spread = (
                (f" +- {m.wn_sigma_radps:.3f}" if m.wn_sigma_radps is not None else ""),
                (f" +- {m.zeta_sigma:.3f}" if m.zeta_sigma is not None else ""),
            )
            lines.append(
                f"  {m.source:<10} wn {m.wn_radps:6.3f}{spread[0]} rad/s   zeta {m.zeta:6.3f}"
                f"{spread[1]}   ({m.method}, fit quality {m.quality:.3f})"
            )
        lines.append("")
        if not self.identified:
            lines.append(f"Identification: not identified ({self.identification_note})")
            return lines
        lines.append(f"Identification ({self.identification_note})")
        lines.append(f"  {'derivative':<10} {'model':>11} {'estimate':>11} {'2-sigma':>9}  moved")
        for d in self.derivatives:
            lines.append(
                f"  {d.name:<10} {d.card:>11.5g} {d.estimate:>11.5g} {d.bound_2sigma:>9.2g}"
                f"  {'<< wrong' if d.moved else ''}"
            )
        lines.append("  " + self.identification_verdict)
        return lines
