"""The hard copy's quick-look page: the frequency and damping the flight shows against what
the models predicted, and, for a lateral-directional maneuver of a surface-driven card, the
derivatives an output-error fit says are wrong (Klein & Morelli's method, ``analysis``).

``quick_look`` works the record out once (``report.quick_look.QuickLook``, kept on the
maneuver record for the page's message and the hard copy); ``draw_quick_look`` draws the
page: the modes on the s-plane, the derivatives against the card, and the table of both.
Its own module so that a failed fit costs the page a line, never the hard copy.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from overplot.analysis.identify import identify_card
from overplot.analysis.quicklook import axis_modes
from overplot.analysis.records import record_from_channels
from overplot.errors import OverplotError
from overplot.report.maneuver import ManeuverRecord, verdicts
from overplot.report.quick_look import DerivativeRow, ModeRow, QuickLook
from overplot.report.quicklook_plots import (
    derivative_bars,
    derivative_table,
    modes_table,
    s_plane,
    verdict_table,
)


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


def quick_look(record: ManeuverRecord) -> QuickLook:
    """The maneuver's quick look, worked out once (the fit being worth doing once) and kept
    on the record for the hard copy and the page."""
    if record.quick_look is None:
        record.quick_look = _work_out(record)
    return record.quick_look


def quick_look_lines(record: ManeuverRecord) -> list[str]:
    """The quick look as text: modes per source, then the identification."""
    return quick_look(record).lines()


def _work_out(record: ManeuverRecord) -> QuickLook:
    look = QuickLook(axis=maneuver_axis(record))
    responses = {"flight": record.flight, **record.predicted}
    try:
        modes = axis_modes(record.t, record.flight, responses, axis=look.axis)
        look.input, look.channel = modes.input, modes.channel
        look.modes = [ModeRow.of(source, mode) for source, mode in modes.modes.items()]
    except (OverplotError, ValueError, np.linalg.LinAlgError) as exc:
        look.modes_note = str(exc)
    card = record.cards.get("lateral")
    if look.axis != "dutch_roll" or card is None:
        look.identification_note = "run for a lateral-directional maneuver of a surface-driven card"
        return look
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
        look.identification_note = f"not possible here: {exc}"
        return look
    estimate = result.estimate
    moved = set(estimate.moved())
    look.identified = True
    look.identification_note = "output error; Cramer-Rao bounds corrected for coloured residuals"
    look.derivatives = [
        DerivativeRow(name, estimate.initial[name], estimate.values[name],
                      estimate.bound_2sigma(name), name in moved)
        for name in estimate.names
    ]  # fmt: skip
    look.identification_verdict = estimate.verdict()  # none from a fit that did not converge
    return look


def draw_quick_look(fig: Figure, record: ManeuverRecord) -> None:
    """The page: the s-plane and the derivative bars side by side, the tables under them."""
    look = quick_look(record)
    fig.text(0.04, 0.925, f"Quick look: {look.axis.replace('_', ' ')} mode (maneuver "
             f"{record.number}, a second-order fit over the maneuver)", fontsize=11,
             weight="bold")  # fmt: skip
    s_plane(fig.add_axes((0.07, 0.55, 0.38, 0.32)), look)
    derivative_bars(fig.add_axes((0.58, 0.55, 0.38, 0.32)), look)
    if look.identified:
        fig.text(0.04, 0.475, f"Identification ({look.identification_note}): "
                 f"{look.identification_verdict}", fontsize=8.5)  # fmt: skip
    modes_table(fig.add_axes((0.04, 0.30, 0.44, 0.14)), look)
    verdict_table(fig.add_axes((0.04, 0.04, 0.44, 0.22)), verdicts(record))
    derivative_table(fig.add_axes((0.54, 0.04, 0.42, 0.40)), look)
