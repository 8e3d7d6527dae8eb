"""Benchmark of the nonlinear aircraft: the F-16 model's cost per derivative call and per
integration step, beside JSBSim's f16 measured in the same run; and the time to build one
test point (trim, linearize, discretize, model cards).

The F-16's equations are compiled by numba (``overplot.aircraft.f16_kernel``); the trim
before the timings compiles them or loads them from numba's cache, so no timing includes that.
Two fresh processes, given an empty cache directory of their own, measure it: importing the
model and evaluating it once, compiling, then again from that cache.

Targets (issue 3): within 3x of JSBSim's per-step speed; one test point built in < 1 s.
Run: ``.venv/bin/python bench/bench_aircraft.py``.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
import timeit

import jsbsim
import numpy as np

from overplot.aircraft.f16 import F16
from overplot.aircraft.model import FlightCondition
from overplot.aircraft.trim import trim
from overplot.bank.build import build_testpoint
from overplot.bank.testpoints import parse_cards
from table import header, row

STEP_S = 0.01  # 100 Hz
SIM_SECONDS = 20.0


def rk4_seconds_per_wall_second(model: F16, x0: np.ndarray, u: np.ndarray) -> float:
    f = model.derivatives
    x = x0.copy()
    steps = int(SIM_SECONDS / STEP_S)
    start = time.perf_counter()
    for _ in range(steps):
        k1 = f(x, u)
        k2 = f(x + 0.5 * STEP_S * k1, u)
        k3 = f(x + 0.5 * STEP_S * k2, u)
        k4 = f(x + STEP_S * k3, u)
        x = x + (STEP_S / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
    return SIM_SECONDS / (time.perf_counter() - start)


def jsbsim_f16() -> jsbsim.FGFDMExec:
    jsbsim.FGJSBBase().debug_lvl = 0  # silence the banner and the mass report
    fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
    fdm.load_model("f16")
    fdm["ic/h-sl-ft"] = 10000.0
    fdm["ic/vt-fps"] = 600.0
    fdm.run_ic()
    fdm.do_trim(1)
    fdm.set_dt(STEP_S)
    return fdm


def jsbsim_seconds_per_wall_second(fdm: jsbsim.FGFDMExec) -> float:
    steps = int(SIM_SECONDS / STEP_S)
    start = time.perf_counter()
    for _ in range(steps):
        fdm.run()
    return SIM_SECONDS / (time.perf_counter() - start)


FIRST_EVALUATION = """
import time
start = time.perf_counter()
import numpy as np
from overplot.aircraft.f16 import F16
x, u = np.zeros(13), np.array([0.5, 0.0, 0.0, 0.0])
x[0] = 500.0
F16().derivatives(x, u)
F16().outputs(x, u)
print(time.perf_counter() - start)
"""


def first_evaluation_s(cache_dir: str) -> float:
    """Import and first evaluation in a fresh process whose numba cache is ``cache_dir``."""
    done = subprocess.run(
        [sys.executable, "-c", FIRST_EVALUATION],
        env={**os.environ, "NUMBA_CACHE_DIR": cache_dir},
        capture_output=True,
        text=True,
        check=True,
    )
    return float(done.stdout)


def main() -> None:
    model = F16(xcg=0.35)
    point = trim(model, FlightCondition(alt_ft=10000.0, vt_fps=600.0, xcg=0.35))
    x0 = np.array([point.state[n] for n in model.state_names])
    u = np.array([point.controls[n] for n in model.control_names])

    per_call_us = (
        min(timeit.repeat(lambda: model.derivatives(x0, u), number=5000, repeat=5)) / 5000 * 1e6
    )
    ours_rate = max(rk4_seconds_per_wall_second(model, x0, u) for _ in range(3))
    fdm = jsbsim_f16()
    theirs_rate = max(jsbsim_seconds_per_wall_second(fdm) for _ in range(3))
    ours_step_us = 1e6 * STEP_S / ours_rate
    theirs_step_us = 1e6 * STEP_S / theirs_rate

    with tempfile.TemporaryDirectory(prefix="overplot-numba-") as cache_dir:
        compiling_s = first_evaluation_s(cache_dir)
        cached_s = first_evaluation_s(cache_dir)

    card = '[[testpoint]]\nname = "TP"\naircraft = "f16"\nvt_fps = 502\nalt_ft = 0\n'
    (testpoint,) = parse_cards(card)
    build_testpoint(testpoint)  # warm the table caches, as a model bank build would
    build_s = min(timeit.repeat(lambda: build_testpoint(testpoint), number=1, repeat=5))

    header("JSBSim", "condition: 10,000 ft, 600 ft/s, level trim; step 0.01 s (100 Hz)")
    row("one 100 Hz step (us): RK4, 4 evaluations, vs JSBSim f16 run()", ours_step_us,
        theirs_step_us, digits=1)  # fmt: skip
    row("one model evaluation (us) vs one JSBSim f16 run()", per_call_us, theirs_step_us, digits=1)
    row("simulated s per wall s at 100 Hz", ours_rate, theirs_rate, digits=0, higher_is_better=True)
    row("build one test point, 2 axes (s)", build_s, digits=4)
    row("fresh process: import, first evaluation, compiling (s)", compiling_s, digits=2)
    row("fresh process: the same from numba's cache (s)", cached_s, digits=2)
    print("\ntargets: per-step cost within 3x of JSBSim's; one test point in < 1 s")


if __name__ == "__main__":
    main()
