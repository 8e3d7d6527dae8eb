"""The one judgment of source time (a new stream or a refusal) and of sequence numbers."""

from __future__ import annotations

import numpy as np

from overplot.channels import Schema
from overplot.telemetry.continuity import (
    BACK_TOLERANCE_S,
    CONFIRM_FRAMES,
    Continuity,
    SeqStep,
    StreamBreak,
    Verdict,
    current_stream,
    sequence_step,
)
from overplot.telemetry.frame import Frame

T, D, L, N = Verdict.TAKEN, Verdict.DUPLICATE, Verdict.OUT_OF_ORDER, Verdict.NEW_STREAM


def _judged(times: list[float], **options: float) -> list[Verdict]:
    continuity = Continuity(**options)  # type: ignore[arg-type]
    return [continuity.judge(t) for t in times]


def test_duplicates_and_a_little_out_of_order_are_refused() -> None:
    assert _judged([1.0, 1.025, 1.025, 1.0, 1.05, 1.05 - BACK_TOLERANCE_S]) == [T, T, D, L, T, L]


def test_one_late_frame_far_behind_never_starts_a_stream() -> None:
    assert _judged([10.0, 2.0, 10.025, 3.0, 10.05]) == [T, L, T, L, T]


def test_a_restarted_source_is_a_new_stream_after_a_few_frames() -> None:
    continuity = Continuity()
    assert continuity.judge(22.0) is T
    restarted = [k * 0.025 for k in range(5)]
    got = [continuity.judge(t) for t in restarted]
    assert got == [L] * (CONFIRM_FRAMES - 1) + [N] + [T] * (5 - CONFIRM_FRAMES)
    assert continuity.last_break == StreamBreak(22.0, restarted[CONFIRM_FRAMES - 1])
    assert continuity.breaks == 1 and continuity.last_t_s == restarted[-1]


def test_the_confirming_frames_must_advance_among_themselves() -> None:
    # The same stale frame repeated is not a stream; a fresh run of advancing ones is.
    got = _judged([22.0, 1.0, 1.0, 1.0, 0.5, 0.525, 0.55], confirm_frames=3)
    assert got == [T, L, L, L, L, L, N]


def test_the_current_stream_of_a_history() -> None:
    schema = Schema.of(["q_dps"])
    times = [20.0, 20.025, 0.0, 0.025, 0.05, 0.075, 0.05]
    frames = [Frame(t, schema, np.zeros(1)) for t in times]
    assert [f.t_s for f in current_stream(frames)] == [0.05, 0.075]
    assert [f.t_s for f in current_stream(frames[:2])] == [20.0, 20.025]


def test_sequence_steps() -> None:
    m, w = 2**32, 1024
    assert sequence_step(5, 4, modulus=m, window=w) == (SeqStep.NEXT, 0)
    assert sequence_step(14, 4, modulus=m, window=w) == (SeqStep.NEXT, 9)
    assert sequence_step(0, m - 1, modulus=m, window=w) == (SeqStep.NEXT, 0)  # it wraps
    assert sequence_step(4, 4, modulus=m, window=w) == (SeqStep.DUPLICATE, 0)
    assert sequence_step(3, 4, modulus=m, window=w) == (SeqStep.LATE, 0)
    assert sequence_step(4 + w + 1, 4, modulus=m, window=w) == (SeqStep.JUMP, 0)
    assert sequence_step(0, 5000, modulus=m, window=w) == (SeqStep.JUMP, 0)
