"""A jittery clock is resampled onto a uniform grid (``telemetry/resample.py``), gaps kept,
and a clock beyond the limit left as recorded, both with a note."""

from pathlib import Path

import numpy as np
import pytest

from overplot.telemetry.resample import GAP_PERIODS, JITTER_LIMIT, Clock, uniform_grid
from overplot.telemetry.sources import open_frames, read_table

PERIOD_S = 0.04
AMPLITUDE = 2.0
OMEGA = 2 * np.pi * 0.7  # rad/s: 36 samples a cycle


def _jittery_t(n: int, jitter: float, seed: int = 15) -> np.ndarray:
    """Times k * period, each moved by up to ``jitter / 2`` of a period either way, so that
    no step departs from the period by more than ``jitter`` of it."""
    rng = np.random.default_rng(seed)
    return PERIOD_S * (np.arange(n) + rng.uniform(-jitter / 2, jitter / 2, n))


def _write(path: Path, t: np.ndarray, alpha: np.ndarray, q: np.ndarray) -> Path:
    rows = ["t,alpha_deg,q_dps"] + [
        f"{a!r},{b!r},{c!r}" for a, b, c in zip(t.tolist(), alpha.tolist(), q.tolist(), strict=True)
    ]
    path.write_text("\n".join(rows) + "\n")
    return path


def _bound(t: np.ndarray) -> float:
    """Linear interpolation's error over a step h of A sin(w t): h^2 / 8 * max|f''|."""
    return float(np.max(np.diff(t))) ** 2 / 8 * AMPLITUDE * OMEGA**2


def test_two_percent_jitter_is_resampled_onto_the_sine_at_the_grid_times(tmp_path: Path) -> None:
    t = _jittery_t(500, 0.02)
    sine = AMPLITUDE * np.sin(OMEGA * t)
    table = read_table(_write(tmp_path / "j.csv", t, sine, np.cos(OMEGA * t)))
    steps = np.diff(table.t_s)
    period = float(np.median(np.diff(t)))
    assert steps == pytest.approx(np.full(steps.size, period), rel=1e-9)
    assert table.t_s[0] == t[0] and table.t_s[-1] <= t[-1]
    error = np.abs(table.channel("alpha_deg") - AMPLITUDE * np.sin(OMEGA * table.t_s))
    assert 0 < error.max() <= _bound(t)
    jitter = float(np.max(np.abs(np.diff(t) - period)) / period)
    assert 0.015 < jitter <= 0.02
    (note,) = table.input.notes
    ms = f"{period * 1e3:.4g} ms"
    assert note == f"clock jitter up to {100 * jitter:.1f} % of the {ms} period: resampled " \
        f"onto a uniform {ms} grid"  # fmt: skip
    assert table.input.frames_read == t.size  # what the file held


def test_a_gap_stays_a_gap_and_a_nan_is_never_bridged(tmp_path: Path) -> None:
    gap_s = 30.0
    t = _jittery_t(400, 0.03)
    t[200:] += gap_s
    alpha = AMPLITUDE * np.sin(OMEGA * t)
    alpha[50] = np.nan
    table = read_table(_write(tmp_path / "g.csv", t, alpha, np.zeros_like(t)))
    period = float(np.median(np.diff(t)))
    steps = np.diff(table.t_s)
    (gap,) = np.nonzero(steps > GAP_PERIODS * period)[0]
    assert table.t_s[gap] <= t[199] and table.t_s[gap + 1] == t[200]  # each segment from its own
    assert np.delete(steps, gap) == pytest.approx(np.full(steps.size - 1, period), rel=1e-9)
    values = table.channel("alpha_deg")
    missing = np.nonzero(np.isnan(values))[0]
    assert missing.size in (1, 2) and np.all((table.t_s[missing] > t[49]) &
                                             (table.t_s[missing] < t[51]))  # fmt: skip
    finite = ~np.isnan(values)
    error = np.abs(values[finite] - AMPLITUDE * np.sin(OMEGA * table.t_s[finite]))
    assert error.max() <= _bound(np.delete(t, 199))


def test_ten_percent_is_left_as_recorded_with_a_note(tmp_path: Path) -> None:
    t = _jittery_t(300, 0.1)
    table = read_table(_write(tmp_path / "x.csv", t, np.sin(t), np.cos(t)))
    assert np.array_equal(table.t_s, t)
    clock = Clock.of(t)
    assert JITTER_LIMIT < clock.jitter <= 0.1
    (note,) = table.input.notes
    assert note.startswith(f"clock jitter up to {100 * clock.jitter:.1f} % of the ")
    assert "over the 5 % that is resampled: left as recorded" in note


def test_a_uniform_file_keeps_its_bits_and_the_engine_takes_the_frames_as_recorded(
    tmp_path: Path,
) -> None:
    t = np.arange(200) * 0.025
    uniform = read_table(_write(tmp_path / "u.csv", t, np.sin(t), np.cos(t)))
    assert np.array_equal(uniform.t_s, t) and uniform.input.notes == []
    jittery = _write(tmp_path / "j.csv", _jittery_t(200, 0.02), np.sin(t), np.cos(t))
    frames = open_frames(jittery)
    assert [f.t_s for f in frames] == _jittery_t(200, 0.02).tolist()
    (note,) = frames.input.notes
    assert note.endswith("each model tick is interpolated between the frames around it")


def test_the_grid_ends_at_the_last_sample_despite_rounding() -> None:
    t = np.array([0.0, 0.1, 0.2, 0.30000000000000004 - 1e-12])
    assert uniform_grid(t, 0.1).size == 4 and uniform_grid(t[:3], 0.1).size == 3
