"""The quick-look page: which mode a maneuver exercised, the frequency and damping of a
response whose mode is known in closed form, its pole on the s-plane, and the hard copy's page
(the s-plane, the tables and the bars, read back with pdftotext)."""

from __future__ import annotations

import math
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from overplot.analysis.modes import ModeEstimate
from overplot.report import ManeuverRecord, quick_look, quick_look_lines, write_hard_copy
from overplot.report.quick_look import DerivativeRow, ModeRow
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
    assert "Identification: not identified (run for a lateral-directional maneuver" in "\n".join(
        lines
    )


def test_the_lines_are_worked_out_once(record: ManeuverRecord) -> None:
    first, lines = quick_look(record), quick_look_lines(record)
    record.flight["q_dps"] = np.zeros_like(record.t)  # would change the estimate
    assert quick_look(record) is first and quick_look_lines(record) == lines


def test_the_axis_is_the_one_whose_surfaces_moved_most_of_their_travel(
    record: ManeuverRecord,
) -> None:
    t = record.t
    # 4 deg of elevator is 8 % of its 50 deg travel; 4 deg of aileron 9 % of 43 deg.
    record.flight["aileron_deg"] = np.where(t < 2.0, 0.0, 4.0)
    assert maneuver_axis(record) == "dutch_roll"
    record.flight["aileron_deg"] = np.where(t < 2.0, 0.0, 3.0)  # 7 %
    assert maneuver_axis(record) == "pitch"


def _pages(path: Path) -> list[str]:
    text = subprocess.run(
        ["pdftotext", "-layout", str(path), "-"], capture_output=True, text=True, check=True
    ).stdout
    return text.split("\f")[:-1]


def test_the_hard_copys_quick_look_page_has_the_s_plane_the_tables_and_the_bars(
    record: ManeuverRecord, tmp_path: Path
) -> None:
    page = _pages(write_hard_copy(record, tmp_path / "pitch.pdf"))[1]
    assert "Quick look: pitch mode (maneuver 7" in page
    assert "Modes on the s-plane" in page and "real part, rad/s" in page
    assert "Modes, input elevator_deg, response q_dps" in page
    assert "Verdicts on the linear prediction" in page and "not identified" in page
    q_row = next(line for line in page.splitlines() if line.split()[:1] == ["q_dps"])
    assert q_row.split()[1:] == ["disagrees", "yes", "0.210", "0.02"]  # the record's score
    # An identification (its numbers made up here): the bars and their table.
    look = quick_look(record)
    look.identified, look.identification_note = True, "output error"
    look.derivatives = [DerivativeRow("N_beta", 2.0, 3.2, 0.3, True),
                        DerivativeRow("L_p", -1.1, -1.05, 0.2, False)]  # fmt: skip
    look.identification_verdict = "derivatives the flight says are wrong: N_beta"
    page = _pages(write_hard_copy(record, tmp_path / "identified.pdf"))[1]
    assert "Identified derivatives, estimate / card value" in page and "N_beta" in page
    assert "derivatives the flight says are wrong: N_beta" in page
    assert re.search(r"N_beta\s+2\s+3\.2\s+0\.3\s+<< wrong", page), page


def test_a_modes_pole_and_its_uncertainty_on_the_s_plane() -> None:
    # The pole is the root of s^2 + 2 zeta wn s + wn^2; its sigma is wn's and zeta's carried
    # by the derivatives, here by finite differences.
    wn, zeta, sw, sz = 2.5, 0.3, 0.05, 0.02
    row = ModeRow.of("flight", ModeEstimate(wn, zeta, "fit", 0.99, 0.1, 0, None, sw, sz))
    root = max(np.roots([1.0, 2 * zeta * wn, wn**2]), key=lambda r: r.imag)
    assert (row.re_radps, row.im_radps) == pytest.approx((root.real, root.imag), rel=1e-12)
    h = 1e-6

    def pole(w: float, z: float) -> complex:
        return complex(max(np.roots([1.0, 2 * z * w, w**2]), key=lambda r: r.imag))

    d_wn = (pole(wn + h, zeta) - pole(wn - h, zeta)) / (2 * h)
    d_zeta = (pole(wn, zeta + h) - pole(wn, zeta - h)) / (2 * h)
    assert row.re_sigma_radps == pytest.approx(math.hypot(d_wn.real * sw, d_zeta.real * sz))
    assert row.im_sigma_radps == pytest.approx(math.hypot(d_wn.imag * sw, d_zeta.imag * sz))
