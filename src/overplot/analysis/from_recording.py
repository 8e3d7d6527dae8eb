"""Maneuvers of an overplot recording as identification records.

The recording holds every frame in (absolute telemetry), the session's model cards, the trim
captured at each initialize, and each maneuver's start and end; a maneuver becomes a
``Record`` of perturbations from the trim in force when it began.
"""

from __future__ import annotations

import numpy as np

from overplot.analysis.airframe import AXES, FLOWN_CHANNELS
from overplot.analysis.identify import CARD_AXES
from overplot.analysis.records import Record, record_from_channels
from overplot.errors import ModelError
from overplot.lti.card import ModelCard
from overplot.record import Recording


def recording_cards(recording: Recording) -> dict[str, ModelCard]:
    """The session's model cards, by axis, as the recording keeps them."""
    session = recording.session
    if session is None:
        raise ModelError(f"{recording.folder}: the recording holds no session (no model cards)")
    return dict(session.cards)


def maneuver_axis(recording: Recording, number: int) -> str:
    """Which axis maneuver ``number`` exercised: the one whose pilot controls moved most,
    pitch stick against roll stick and pedals (inches)."""
    entry = recording.whole_maneuver(number, stream="frames")
    t = recording.frames["t"]
    span = (t >= entry.t_start) & (t <= entry.t_end)

    def movement(controls: tuple[str, ...]) -> float:
        return max(
            (float(np.ptp(recording.frames[c][span])) for c in controls if c in recording.frames),
            default=0.0,
        )

    pitch, lateral = (AXES[CARD_AXES[axis]].controls for axis in ("longitudinal", "lateral"))
    return "longitudinal" if movement(pitch) >= movement(lateral) else "lateral"


def maneuver_record(recording: Recording, number: int, card: ModelCard) -> Record:
    """Maneuver ``number`` as a record of the identification model of ``card``'s axis, as
    perturbations from the trim captured at the initialize before it."""
    entry = recording.whole_maneuver(number, stream="frames")
    form = AXES[CARD_AXES[card.axis]]
    keep = entry.span(recording.frames["t"])
    trim = recording.trim_before(entry)
    channels = {name: values[keep] for name, values in recording.frames.items()}
    return record_from_channels(
        recording.frames["t"][keep],
        channels,
        inputs=form.inputs,
        outputs=form.outputs,
        trim=trim,
        name=f"maneuver {number}",
    )


def flown_samples(recording: Recording, numbers: list[int]) -> dict[str, np.ndarray]:
    """The measured speed and altitude (``airframe.FLOWN_CHANNELS``, absolute) over the
    maneuvers ``numbers``, for ``airframe.flown_condition``; a channel the recording lacks
    is left out."""
    t = recording.frames["t"]
    spans = [recording.whole_maneuver(n, stream="frames").span(t) for n in numbers]
    return {
        c: np.concatenate([recording.frames[c][span] for span in spans])
        for c in FLOWN_CHANNELS
        if c in recording.frames
    }
