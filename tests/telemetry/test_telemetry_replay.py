"""Replay pacing on an injected clock: 1x, faster, slower and as fast as possible, for an
asyncio consumer (``replay``) and a blocking one (``paced``, what the engine's replay uses)."""

from __future__ import annotations

import asyncio
import datetime as dt
import time
from pathlib import Path

import numpy as np
import pytest

from overplot.channels import Schema
from overplot.telemetry.ch10_writer import Ch10Writer
from overplot.telemetry.frame import Frame
from overplot.telemetry.replay import LoopClock, VirtualClock, paced, replay
from overplot.telemetry.sources import open_frames

SCHEMA = Schema.of(["alpha_deg"])


def _frames(times: list[float]) -> list[Frame]:
    return [Frame(t, SCHEMA, np.array([float(np.float32(t))])) for t in times]  # float32-exact


async def _collect(frames, **options) -> list[Frame]:
    return [f async for f in replay(frames, **options)]


@pytest.mark.parametrize("speed", [1.0, 2.0, 0.5])
def test_frames_are_released_at_source_time_over_speed(speed: float) -> None:
    times = [10.0, 10.025, 10.5, 12.0]
    for blocking in (False, True):
        clock = VirtualClock(start=100.0)
        frames = _frames(times)
        got = (
            list(paced(frames, speed=speed, clock=clock))
            if blocking
            else asyncio.run(_collect(frames, speed=speed, clock=clock))
        )
        assert [f.t_s for f in got] == times
        assert clock.deadlines == [100.0 + (t - 10.0) / speed for t in times[1:]]
        assert clock.slept_s == pytest.approx(2.0 / speed)


def test_a_slow_consumer_catches_up_without_skipping() -> None:
    clock = VirtualClock()
    got = []
    for frame in paced(_frames([0.0, 0.1, 0.2, 0.3]), speed=1.0, clock=clock):
        got.append(frame.t_s)
        if frame.t_s == 0.1:
            clock.time += 0.5  # the consumer took half a second over this frame
    assert got == [0.0, 0.1, 0.2, 0.3] and clock.deadlines == [0.1, 0.2, 0.3]
    assert clock.slept_s == pytest.approx(0.1) and clock.time == pytest.approx(0.6)


def test_as_fast_as_possible_never_sleeps() -> None:
    clock = VirtualClock()
    got = asyncio.run(_collect(_frames([k * 0.025 for k in range(200)]), speed=0, clock=clock))
    assert len(got) == 200 and clock.deadlines == [] and clock.slept_s == 0.0
    assert len(list(paced(_frames([0.0, 1.0]), speed=0, clock=clock))) == 2
    assert clock.deadlines == []


def test_a_negative_speed_is_refused() -> None:
    with pytest.raises(ValueError, match="speed is -1"):
        asyncio.run(_collect(_frames([0.0]), speed=-1))
    with pytest.raises(ValueError, match="speed is -1"):
        list(paced(_frames([0.0]), speed=-1))


def test_the_loop_clock_paces_for_real() -> None:
    async def main() -> float:
        loop = asyncio.get_running_loop()
        start = loop.time()
        await _collect(_frames([0.0, 0.02, 0.04]), speed=1.0, clock=LoopClock())
        return loop.time() - start

    assert asyncio.run(main()) >= 0.04 - 1e-3
    start = time.monotonic()
    list(paced(_frames([0.0, 0.02, 0.04]), speed=2.0))
    assert time.monotonic() - start >= 0.02 - 1e-3


def test_a_replayed_file_is_chapter_10_too(tmp_path: Path) -> None:
    frames = _frames([k / 40 for k in range(10)])
    with Ch10Writer(SCHEMA, tmp_path / "a.c10", 40.0, date=dt.date(2026, 1, 2)) as writer:
        for frame in frames:
            writer.write(frame)

    async def main() -> list[Frame]:
        return [f async for f in replay(open_frames(tmp_path / "a.c10"), speed=0)]

    got = asyncio.run(main())
    assert all(a.same_sample(b) for a, b in zip(frames, got, strict=True))
