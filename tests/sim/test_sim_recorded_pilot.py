"""The recorded pilot (``sim/recorded_pilot.py``): a file's controls at the simulator's
frames, linearly interpolated, a control the file lacks held at zero."""

from pathlib import Path

import numpy as np
import pytest

from overplot.sim.recorded_pilot import RecordedPilot


def test_controls_are_the_file_s_interpolated_and_a_missing_one_is_zero(tmp_path: Path) -> None:
    t = np.arange(0.0, 5.0, 0.05)  # 20 Hz: the simulator's 40 Hz frames fall between
    pitch, roll = np.sin(3 * t), np.cos(2 * t)
    pitch[7] = np.nan  # a dropout: its neighbours bridge it
    rows = ["t,stick_pitch_in,stick_roll_in"] + [
        f"{a!r},{b!r},{c!r}"
        for a, b, c in zip((t + 100.0).tolist(), pitch.tolist(), roll.tolist(), strict=True)
    ]
    (tmp_path / "c.csv").write_text("\n".join(rows) + "\n")
    pilot = RecordedPilot(tmp_path / "c.csv")
    assert pilot.held == ("pedal_in",) and pilot.duration_s == pytest.approx(5.0)
    for k in range(1, 2 * t.size - 2, 2):  # the midpoints: the mean of the two around
        controls = pilot.controls(k * 0.025)
        i = k // 2
        assert controls["stick_roll_in"] == pytest.approx((roll[i] + roll[i + 1]) / 2, abs=1e-12)
        assert controls["pedal_in"] == 0.0
        if i not in (6, 7):
            assert controls["stick_pitch_in"] == pytest.approx((pitch[i] + pitch[i + 1]) / 2)
    assert pilot.controls(0.35)["stick_pitch_in"] == pytest.approx((pitch[6] + pitch[8]) / 2)
