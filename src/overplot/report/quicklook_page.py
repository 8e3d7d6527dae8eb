"""The hard copy's quick-look page: the frequency and damping the flight shows against what
the models predicted, and, for a lateral-directional maneuver of a surface-driven card, the
derivatives an output-error fit says are wrong (Klein & Morelli's method, ``analysis``).

Its own module so that a failed fit costs the page a line, never the hard copy.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from overplot.analysis.identify import identify_card
from overplot.analysis.quicklook import axis_modes
from overplot.analysis.records import record_from_channels
from overplot.errors import OverplotError
from overplot.report.maneuver import ManeuverRecord


def maneuver_axis(record: ManeuverRecord) -> str:
    """The mode a maneuver exercised: the axis whose surfaces moved most of their travel
    (the cards' position limits; a surface without limits does not count)."""
    limits = record.limits

    def used(surface: str) -> float:
        values = record.flight.get(surface)
        limit = limits.get(surface)
        if values is None or limit is None or not np.any(np.isfinite(values)):
            return 0.0
        return float(np.nanmax(values) - np.nanmin(values)) / (limit.max - limit.min)

    return (
        "pitch"
        if used("elevator_deg") >= max(used("aileron_deg"), used("rudder_deg"))
        else "dutch_roll"
    )


def quick_look_lines(record: ManeuverRecord) -> list[str]:
    """The page's text: modes per source, then the identification (the text is kept on the
    record, the fit being worth doing once)."""
    if record.quick_look is None:
        record.quick_look = _work_out(record)
    lines: list[str] = record.quick_look
    return lines


def _work_out(record: ManeuverRecord) -> list[str]:
    axis = maneuver_axis(record)
    lines = [f"Quick look: {axis.replace('_', ' ')} mode (a second-order fit over the maneuver)"]
    responses = {"flight": record.flight, **record.predicted}
    try:
        modes = axis_modes(record.t, record.flight, responses, axis=axis)
        lines.append(f"  input {modes.input}, response {modes.channel}")
        for source, mode in modes.modes.items():
            lines.append(
                f"  {source:<10} wn {mode.wn_radps:6.3f} rad/s   zeta {mode.zeta:6.3f}   "
                f"({mode.method}, fit quality {mode.quality:.3f})"
            )
    except (OverplotError, ValueError, np.linalg.LinAlgError) as exc:
        lines.append(f"  no estimate: {exc}")
    lines.append("")
    card = record.cards.get("lateral")
    if axis != "dutch_roll" or card is None:
        lines.append(
            "Identification: run for a lateral-directional maneuver of a surface-driven card"
        )
        return lines
    try:
        zeros = dict.fromkeys(record.flight, 0.0)  # the traces are already minus trim
        maneuver = record_from_channels(
            record.t,
            record.flight,
            inputs=card.model.inputs,
            outputs=("beta_deg", "p_dps", "r_dps", "phi_deg", "ny_g"),
            trim=zeros,
            name=f"maneuver {record.number}",
        )
        result = identify_card(card, [maneuver])
    except (OverplotError, ValueError, KeyError, np.linalg.LinAlgError) as exc:
        lines.append(f"Identification: not possible here ({exc})")
        return lines
    estimate = result.estimate
    lines.append(
        "Identification (output error; Cramer-Rao bounds corrected for coloured residuals)"
    )
    lines.append(f"  {'derivative':<10} {'model':>11} {'estimate':>11} {'2-sigma':>9}  moved")
    moved = set(estimate.moved())
    for name in estimate.names:
        lines.append(
            f"  {name:<10} {estimate.initial[name]:>11.5g} {estimate.values[name]:>11.5g} "
            f"{estimate.bound_2sigma(name):>9.2g}  {'<< wrong' if name in moved else ''}"
        )
    lines.append("  " + estimate.verdict())  # no verdict at all from a fit that did not converge
    return lines


def draw_quick_look(fig: Figure, record: ManeuverRecord) -> None:
    fig.text(
        0.03, 0.93, "\n".join(quick_look_lines(record)), fontsize=8.5, va="top", family="monospace"
    )
