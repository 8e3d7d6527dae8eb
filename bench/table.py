"""The one table layout every benchmark prints: measure, overplot, baseline, ratio."""

from __future__ import annotations

import platform
import time
from collections.abc import Callable

import numpy as np

WIDTH = 60


def header(baseline: str, context: str) -> None:
    print(f"machine: {platform.machine()} {platform.processor() or ''}".rstrip()
          + f", python {platform.python_version()}, numpy {np.__version__}")  # fmt: skip
    print(context)
    print(f"\n{'measure':<{WIDTH}}{'overplot':>12}{baseline:>12}{'ratio':>9}")


def row(label: str, ours: float, theirs: float | None = None, *, digits: int = 2,
        higher_is_better: bool = False) -> None:  # fmt: skip
    """One line; the ratio says how many times better overplot is (below 1: worse)."""
    theirs_text = "" if theirs is None else f"{theirs:.{digits}f}"
    ratio = ""
    if theirs is not None:
        ratio = f"{(ours / theirs if higher_is_better else theirs / ours):.2f}x"
    print(f"{label:<{WIDTH}}{ours:>12.{digits}f}{theirs_text:>12}{ratio:>9}")


def best_of(repeats: int, run: Callable[[], object]) -> float:
    """The shortest of ``repeats`` timings of ``run``, s (the least disturbed by the machine)."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return min(times)
