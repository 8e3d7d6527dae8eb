"""Replay frames paced by their source time: at 1x, at any factor, or as fast as possible.

Live and replay share one path (DESIGN.md): a recording replayed here feeds the same pool and
engine as a live stream, only the clock differs. Frame ``k`` is released at

    wall(k) = wall(0) + (t_s(k) - t_s(0)) / speed

on an injectable clock, so tests run a one-hour replay in no wall time (``VirtualClock``).
A replay that falls behind (a slow consumer) does not sleep and does not skip: it catches up.
The same schedule paces an asyncio consumer (``replay``) and a blocking one (``paced``: the
engine's replay of a file, ``compare.replay``). A file's frames: ``sources.open_frames``.
"""

from __future__ import annotations

import asyncio
import time
from collections.abc import AsyncIterator, Iterable, Iterator
from typing import Protocol

from overplot.telemetry.frame import Frame

# When replaying as fast as possible, hand control back to the event loop this often so the
# display and the receivers keep running.
_YIELD_EVERY = 64


class Clock(Protocol):
    """Monotonic time in seconds, and two ways to wait for a moment on it: blocking, and in
    an event loop."""

    def now(self) -> float: ...

    def wait_until(self, deadline: float) -> None: ...

    async def sleep_until(self, deadline: float) -> None: ...


class LoopClock:
    """The monotonic clock an asyncio event loop keeps by default (the default clock)."""

    def now(self) -> float:
        return time.monotonic()

    def wait_until(self, deadline: float) -> None:
        delay = deadline - self.now()
        if delay > 0:
            time.sleep(delay)

    async def sleep_until(self, deadline: float) -> None:
        delay = deadline - self.now()
        if delay > 0:
            await asyncio.sleep(delay)


class VirtualClock:
    """A clock that jumps to each deadline at once, noting each deadline it was asked to wait
    for (``deadlines``) and how long it was asked to wait in all (``slept_s``)."""

    def __init__(self, start: float = 0.0) -> None:
        self.time = start
        self.slept_s = 0.0
        self.deadlines: list[float] = []

    def now(self) -> float:
        return self.time

    def wait_until(self, deadline: float) -> None:
        self.deadlines.append(deadline)
        if deadline > self.time:
            self.slept_s += deadline - self.time
            self.time = deadline

    async def sleep_until(self, deadline: float) -> None:
        self.wait_until(deadline)
        await asyncio.sleep(0)


def _check_speed(speed: float) -> None:
    if speed < 0:
        raise ValueError(f"speed is {speed}, expected 0 (as fast as possible) or more")


def _schedule(
    frames: Iterable[Frame], speed: float, clock: Clock
) -> Iterator[tuple[Frame, float | None]]:
    """Each frame with the moment it is due on ``clock`` (None: at once). The first frame
    sets the origin when it comes, so time spent opening the source is not made up."""
    start_wall: float | None = None
    start_t = 0.0
    for frame in frames:
        if speed == 0:
            yield frame, None
        elif start_wall is None:
            start_wall, start_t = clock.now(), frame.t_s
            yield frame, None
        else:
            yield frame, start_wall + (frame.t_s - start_t) / speed


def paced(
    frames: Iterable[Frame], *, speed: float = 1.0, clock: Clock | None = None
) -> Iterator[Frame]:
    """``frames`` at the pace of their source time, blocking between them (as ``replay``)."""
    _check_speed(speed)
    clock = clock or LoopClock()
    for frame, deadline in _schedule(frames, speed, clock):
        if deadline is not None:
            clock.wait_until(deadline)
        yield frame


async def replay(
    frames: Iterable[Frame], *, speed: float = 1.0, clock: Clock | None = None
) -> AsyncIterator[Frame]:
    """Yield ``frames`` at the pace of their source time.

    Parameters
    ----------
    frames
        In time order (a ``FrameTable.frames()``, a ``Ch10Reader``, ``sources.open_frames``).
    speed
        1 for real time, 2 for twice as fast, 0.5 for half speed; 0 for as fast as possible.
    clock
        The clock to pace by (default: the event loop's).
    """
    _check_speed(speed)
    clock = clock or LoopClock()
    for k, (frame, deadline) in enumerate(_schedule(frames, speed, clock)):
        if deadline is not None:
            await clock.sleep_until(deadline)
        elif speed == 0 and k % _YIELD_EVERY == _YIELD_EVERY - 1:
            await asyncio.sleep(0)
        yield frame
