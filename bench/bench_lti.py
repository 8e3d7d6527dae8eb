"""Benchmark of the linear-model core: the real-time Stepper and the batch simulation.

Each figure stands beside scipy.signal.dlsim and python-control's forced_response measured in
the same run on the same model, and the table gives the ratios. Run: ``make bench``.
Targets (issue 2): batch >= 20x faster than dlsim; Stepper p99 <= 20 microseconds per step.

Then the package's own stick-driven pitch models (issue 20): the x29like's 43 states against
the demo's 21, each with its stick deadband, the demo's measured in the same run.
"""

from __future__ import annotations

import time
import warnings

import control
import numpy as np
import scipy.signal as sig

from cards import DEMO, X29LIKE, testpoint_cards
from overplot.lti.card import ModelCard
from overplot.lti.simulate import Stepper, simulate
from overplot.lti.statespace import StateSpace
from table import best_of, header, row

DT_S = 0.025
HOUR_FRAMES = 144_000  # one hour at 40 Hz


def paper_sized_model(seed: int = 0) -> StateSpace:
    """A stable 48-state, 1-input (stick), 5-output discrete model, the paper's size."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(48, 48))
    A *= 0.98 / np.max(np.abs(np.linalg.eigvals(A)))
    return StateSpace(
        A, rng.normal(size=(48, 1)), rng.normal(size=(5, 48)), np.zeros((5, 1)),
        states=[f"x{i}" for i in range(48)], inputs=["stick_pitch_in"],
        outputs=["alpha_deg", "q_dps", "theta_deg", "nz_g", "elevator_deg"], dt_s=DT_S,
    )  # fmt: skip


def step_percentiles_us(step, u: np.ndarray) -> tuple[float, float]:
    samples = np.empty(u.shape[0])
    clock = time.perf_counter_ns
    for k in range(u.shape[0]):
        start = clock()
        step(u[k])
        samples[k] = clock() - start
    return float(np.percentile(samples, 50)) / 1e3, float(np.percentile(samples, 99)) / 1e3


def card_figures(card: ModelCard, u: np.ndarray) -> tuple[float, float, float]:
    """A card's model with its deadbands: Stepper p50 and p99 per step (us), batch of ``u`` (s)."""
    stepper = Stepper(card.model, deadbands=card.deadbands)
    for _ in range(2000):  # warm caches
        stepper.step(u[0])
    p50, p99 = step_percentiles_us(stepper.step, u[:50_000])
    return p50, p99, best_of(5, lambda: simulate(card.model, u, deadbands=card.deadbands))


def pitch_models(u: np.ndarray) -> None:
    """The x29like's stick-driven pitch model against the demo's, in the same run."""
    demo = testpoint_cards(*DEMO)["longitudinal"]
    x29 = testpoint_cards(*X29LIKE)["longitudinal"]
    stick = 0.5 * u  # inches, about the deadband's size and past it
    ours, base = card_figures(x29, stick), card_figures(demo, stick)
    print()
    header(
        f"demo {demo.model.order}",
        f"stick-driven pitch models: x29like {X29LIKE[1]} ({x29.model.order} states, "
        f"{len(x29.model.outputs)} outputs) vs demo {DEMO[1]} ({demo.model.order} states, "
        f"{len(demo.model.outputs)} outputs)",
    )
    row("x29like Stepper p50 per step (us) vs the demo's", ours[0], base[0])
    row("x29like Stepper p99 per step (us) vs the demo's", ours[1], base[1])
    row("x29like batch, 1 h at 40 Hz (s) vs the demo's", ours[2], base[2], digits=4)
    print(f"\nx29like batch throughput: {HOUR_FRAMES / ours[2] / 1e6:.1f} M steps/s "
          f"(demo: {HOUR_FRAMES / base[2] / 1e6:.1f})")  # fmt: skip


def main() -> None:
    model = paper_sized_model()
    u = np.random.default_rng(1).normal(size=(HOUR_FRAMES, 1))
    matrices = (model.A, model.B, model.C, model.D, DT_S)
    plant = model.to_control()
    t = np.arange(HOUR_FRAMES) * DT_S

    # Per-step: our Stepper vs one iteration of the loop dlsim runs (x = A x + B u, y = C x + D u).
    stepper = Stepper(model)
    x = np.zeros(48)

    def dlsim_like_step(uk: np.ndarray) -> np.ndarray:
        nonlocal x
        y = model.C @ x + model.D @ uk
        x = model.A @ x + model.B @ uk
        return y

    for _ in range(2000):  # warm caches
        stepper.step(u[0])
    ours_p50, ours_p99 = step_percentiles_us(stepper.step, u[:50_000])
    loop_p50, loop_p99 = step_percentiles_us(dlsim_like_step, u[:50_000])

    batch_s = best_of(5, lambda: simulate(model, u))
    dlsim_s = best_of(2, lambda: sig.dlsim(matrices, u))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        forced_s = best_of(2, lambda: control.forced_response(plant, T=t, U=u[:, 0]))

    header("baseline", "model: 48 states, 1 input, 5 outputs, dt 0.025 s")
    row("Stepper p50 per step (us) vs the numpy loop dlsim runs", ours_p50, loop_p50)
    row("Stepper p99 per step (us) vs the same", ours_p99, loop_p99)
    row("batch, 1 h at 40 Hz (s) vs scipy.signal.dlsim", batch_s, dlsim_s, digits=4)
    row("batch, 1 h at 40 Hz (s) vs control.forced_response", batch_s, forced_s, digits=4)
    print(f"\nbatch throughput: {HOUR_FRAMES / batch_s / 1e6:.1f} M steps/s; "
          f"targets: batch >= 20x dlsim, Stepper p99 <= 20 us")  # fmt: skip
    pitch_models(u)


if __name__ == "__main__":
    main()
