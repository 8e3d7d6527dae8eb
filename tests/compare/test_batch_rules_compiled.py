"""The compiled walk of an initialize's decisions (``batch_decisions.decide_segment``) against
the live rules themselves: ``ManeuverTracker.update`` stepped over the ticks ``at_ticks``
interpolates, and the next initialize taken on the first trimmed frame with a maneuver ended
and none open, on random flights (frames off the tick grid, initializes at odd frames,
inputs held too long, flights ending inside a maneuver, an initialize on the last frame)."""

from __future__ import annotations

import numpy as np
import pytest

from overplot.channels import MANEUVER_QUIET_S
from overplot.compare import batch_decisions
from overplot.compare.batch_decisions import REASONS, decide_segment, tick_at
from overplot.compare.batch_rules import at_ticks, minus_trims, segment_ticks
from overplot.compare.maneuver import DEFAULT_THRESHOLDS, ManeuverTracker

DT_S = 0.025
NAMES = ("stick_pitch_in", "pedal_in", "alpha_deg")
WATCHED = ("stick_pitch_in", "pedal_in")


def live(
    t: np.ndarray,
    values: np.ndarray,
    trim: dict[str, float],
    trimmed: np.ndarray,
    first: int,
    max_s: float,
) -> tuple[int, int, list[list[int]]]:
    """The engine's decisions after an initialize at frame ``first``, by the live tracker."""
    if first == t.size - 1:  # initialized on the last frame: no tick follows
        return 0, -1, []
    ticks, at = at_ticks(t, values, first, DT_S, 4 * t.size + 8)
    tracker = ManeuverTracker(quiet_s=MANEUVER_QUIET_S, max_s=max_s)
    tracker.arm(float(t[first]))
    spans: list[list[int]] = []
    k, ended = 0, False
    for f in range(first + 1, t.size):
        while k < ticks.size and ticks[k] <= t[f] + 1e-9:
            inputs = {c: float(at[k, NAMES.index(c)]) - trim[c] for c in WATCHED}
            started, finished = tracker.update(float(ticks[k]), inputs)
            if finished is not None:
                spans[-1][1:] = [k, REASONS.index(finished.halted_by)]
                ended = True
            if started is not None:
                spans.append([k, -1, -1])
            k += 1
        if trimmed[f] and ended and tracker.current is None:
            return k, f, spans
    if tracker.current is not None:
        spans[-1][1:] = [k, REASONS.index("end of data")]
    return k, -1, spans


def compiled(t, values, trim, trimmed, first, max_s):  # type: ignore[no-untyped-def]
    size, next_init, spans = decide_segment(
        t, values, np.array([NAMES.index(c) for c in WATCHED], dtype=np.int64),
        np.array([trim[c] for c in WATCHED]),
        np.array([DEFAULT_THRESHOLDS[c] for c in WATCHED]),
        trimmed, first, DT_S, MANEUVER_QUIET_S, max_s,
    )  # fmt: skip
    return size, next_init, spans.tolist()


def random_flight(rng: np.random.Generator, on_grid: bool) -> tuple[np.ndarray, np.ndarray]:
    """Quiet stretches and pulses (some held past the maximum length), the last one maybe
    running to the end of the data; frames on the 40 Hz grid or jittered off it."""
    n = int(rng.integers(200, 1200))
    steps = np.full(n - 1, DT_S) if on_grid else DT_S * rng.uniform(0.55, 1.45, n - 1)
    t = np.round(12.3 + np.concatenate(([0.0], np.cumsum(steps))), 9)
    values = rng.normal(0.0, 0.02, (n, len(NAMES)))
    k = int(rng.integers(0, 60))
    while k < n:
        length = int(rng.integers(1, 300))
        column = int(rng.integers(0, 2))
        values[k : k + length, column] += rng.choice([-1.0, 1.0]) * rng.uniform(0.05, 0.6)
        k += length + int(rng.integers(0, 250))
    return t, values


@pytest.mark.parametrize("seed", range(40))
def test_the_walk_decides_as_the_live_tracker(seed: int) -> None:
    rng = np.random.default_rng(seed)
    t, values = random_flight(rng, on_grid=seed % 3 == 0)
    trimmed = rng.random(t.size) < rng.uniform(0.05, 0.9)
    trim = {c: float(rng.normal(0.0, 0.02)) for c in WATCHED}
    max_s = float(rng.choice([1.0, 2.5, 120.0]))
    for first in {0, int(rng.integers(0, t.size)), int(rng.integers(0, t.size)), t.size - 1}:
        got = compiled(t, values, trim, trimmed, first, max_s)
        assert got == live(t, values, trim, trimmed, first, max_s), first


@pytest.mark.parametrize("seed", range(0, 40, 4))
def test_a_walk_with_more_maneuvers_than_room_is_walked_again(
    seed: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(batch_decisions, "SPANS_AT_ONCE", 1)  # room for one maneuver only
    rng = np.random.default_rng(seed)
    t, values = random_flight(rng, on_grid=seed % 3 == 0)
    trimmed = np.zeros(t.size, dtype=bool)  # never trimmed: every maneuver in one segment
    trim = dict.fromkeys(WATCHED, 0.0)
    got = compiled(t, values, trim, trimmed, 0, 2.5)
    assert len(got[2]) > 1
    assert got == live(t, values, trim, trimmed, 0, 2.5)


def test_a_flight_ending_inside_a_held_maneuver() -> None:
    t = np.round(np.arange(400) * DT_S, 9)
    values = np.zeros((t.size, len(NAMES)))
    values[50:, 0] = 0.5  # held to the end: closed too long, never another while held
    trimmed = np.ones(t.size, dtype=bool)
    trim = dict.fromkeys(WATCHED, 0.0)
    got = compiled(t, values, trim, trimmed, 0, 2.0)
    assert got == live(t, values, trim, trimmed, 0, 2.0)
    size, next_init, spans = got
    assert spans == [[50, 130, REASONS.index("too long")]]  # 2 s = 80 ticks
    assert next_init == 130 and size == 131  # tick 130 is processed by frame 130
    values[300:, 0] = 0.0  # centred: a new one may start, and it runs to the end
    values[320:, 1] = -0.3
    got = compiled(t, values, trim, ~np.ones(t.size, dtype=bool), 0, 2.0)
    assert got == live(t, values, trim, ~np.ones(t.size, dtype=bool), 0, 2.0)
    assert got[2][-1] == [320, 400, REASONS.index("end of data")]


def test_the_ticks_round_as_numpy_does() -> None:
    rng = np.random.default_rng(7)
    t_init = rng.uniform(0.0, 1e5, 2000)
    k = rng.integers(0, 200_000, 2000)
    dt = rng.choice([0.025, 0.01, 1 / 60, 0.02])
    want = np.round(t_init + k * dt, 9)
    got = np.array([tick_at(float(a), int(b), float(dt)) for a, b in zip(t_init, k, strict=True)])
    assert np.array_equal(got, want)


def scalar_ticks(t: np.ndarray, values: np.ndarray, first: int, n: int) -> np.ndarray:
    """The session's ticks one at a time: the first frame after the initialize reaching the
    tick (within 1e-9), the channels interpolated from the frame before unless on it."""
    out = []
    for k in range(n):
        tick = float(np.round(t[first] + k * DT_S, 9))
        j = first + 1
        while t[j] + 1e-9 < tick:
            j += 1
        if abs(t[j] - tick) < 1e-9:
            out.append([tick, *values[j]])
        else:
            w = (tick - t[j - 1]) / (t[j] - t[j - 1])
            out.append([tick, *(values[j - 1] + w * (values[j] - values[j - 1]))])
    return np.array(out).reshape(n, 1 + values.shape[1])


@pytest.mark.parametrize("on_grid", [True, False])
def test_every_segments_ticks_at_once_are_each_ones(on_grid: bool) -> None:
    rng = np.random.default_rng(3)
    t, values = random_flight(rng, on_grid=on_grid)
    firsts = np.sort(rng.choice(t.size - 1, 6, replace=False))
    sizes = np.array([min(int(rng.integers(0, 300)), int((t[-1] - t[f]) / DT_S)) for f in firsts])
    sizes[2] = 0  # an initialize with no tick of its own
    ticks, at = segment_ticks(t, values, firsts, sizes, DT_S)
    want = [scalar_ticks(t, values, int(f), int(n)) for f, n in zip(firsts, sizes, strict=True)]
    assert np.array_equal(np.column_stack([ticks, at]), np.vstack(want))


def test_ticks_no_frame_reaches_are_refused() -> None:
    rng = np.random.default_rng(5)
    t, values = random_flight(rng, on_grid=True)
    with pytest.raises(ValueError, match="after the last frame"):
        segment_ticks(t, values, np.array([0]), np.array([t.size + 3]), DT_S)


def test_each_segments_trim_comes_off_its_own_ticks() -> None:
    rng = np.random.default_rng(11)
    rows = rng.normal(0.0, 3.0, (5, 400))
    starts = np.array([0, 17, 17, 250, 399])  # an empty segment, one of a single tick
    trims = rng.normal(0.0, 1.0, (starts.size, 3))
    channels = np.array([4, 0, 2])
    got = minus_trims(rows, channels, trims, starts)
    ends = [*starts[1:], rows.shape[1]]
    for s, (a, b) in enumerate(zip(starts, ends, strict=True)):
        for c, row in enumerate(channels):
            assert np.array_equal(got[c, a:b], rows[row, a:b] - trims[s, c])
