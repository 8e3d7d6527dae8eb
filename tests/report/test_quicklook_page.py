"""The quick-look page: which mode a maneuver exercised, and the frequency and damping of a
response whose mode is known in closed form."""

from __future__ import annotations

import re

import numpy as np
import pytest

from overplot.report import ManeuverRecord, quick_look_lines
from overplot.report.quicklook_page import maneuver_axis


def test_a_pitch_pulse_shows_the_mode_it_excites(
    record: ManeuverRecord, pitch_mode: tuple[float, float]
) -> None:
    wn_radps, damping = pitch_mode
    lines = quick_look_lines(record)
    assert lines[0].startswith("Quick look: pitch mode")
    assert "input stick_pitch_in" not in lines[1] and "response q_dps" in lines[1]
    flight = next(line for line in lines if line.strip().startswith("flight"))
    wn, zeta = (float(x) for x in re.findall(r"(?:wn|zeta)\s+([-\d.]+)", flight))
    assert wn == pytest.approx(wn_radps, rel=0.02) and zeta == pytest.approx(damping, rel=0.05)
    assert "Identification: run for a lateral-directional maneuver" in "\n".join(lines)


def test_the_lines_are_worked_out_once(record: ManeuverRecord) -> None:
    first = quick_look_lines(record)
    record.flight["q_dps"] = np.zeros_like(record.t)  # would change the estimate
    assert quick_look_lines(record) is first


def test_the_axis_is_the_one_whose_surfaces_moved_most_of_their_travel(
    record: ManeuverRecord,
) -> None:
    t = record.t
    # 4 deg of elevator is 8 % of its 50 deg travel; 4 deg of aileron 9 % of 43 deg.
    record.flight["aileron_deg"] = np.where(t < 2.0, 0.0, 4.0)
    assert maneuver_axis(record) == "dutch_roll"
    record.flight["aileron_deg"] = np.where(t < 2.0, 0.0, 3.0)  # 7 %
    assert maneuver_axis(record) == "pitch"
