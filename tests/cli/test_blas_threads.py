"""The ``overplot`` command runs BLAS on one thread unless the user set it: asked of every
OpenBLAS loaded (numpy's and scipy's) in a process that imports the command, as the entry
point does, then numpy and scipy's linear algebra."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

# Each OpenBLAS loaded (from /proc/self/maps), asked its thread count through its own call.
ASK = """
import re, ctypes
import overplot.cli
import numpy.linalg, scipy.linalg
names = ("scipy_openblas_get_num_threads64_", "scipy_openblas_get_num_threads",
         "openblas_get_num_threads64_", "openblas_get_num_threads")
libs = sorted(set(re.findall(r"(/\\S*openblas\\S*\\.so\\S*)", open("/proc/self/maps").read())))
counts = []
for path in libs:
    lib = ctypes.CDLL(path)
    name = next(n for n in names if hasattr(lib, n))
    counts.append(getattr(lib, name)())
print(*counts)
"""

VARIABLES = ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "MKL_NUM_THREADS", "OMP_NUM_THREADS")


def _threads(**set_: str) -> list[int]:
    env = {k: v for k, v in os.environ.items() if k not in VARIABLES} | set_
    run = subprocess.run([sys.executable, "-c", ASK], env=env, capture_output=True, text=True,
                         timeout=60, check=True)  # fmt: skip
    counts = [int(n) for n in run.stdout.split()]
    assert len(counts) == 2, run.stdout  # numpy's and scipy's
    return counts


def test_the_command_runs_blas_on_one_thread() -> None:
    assert _threads() == [1, 1]


@pytest.mark.parametrize("variable", ["OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS"])
def test_a_users_own_setting_is_kept(variable: str) -> None:
    # OpenBLAS gives no more threads than the machine has cores
    assert _threads(**{variable: "2"}) == [min(2, os.cpu_count() or 1)] * 2
