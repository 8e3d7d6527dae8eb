"""The real-time Stepper, the batch simulation and scipy's dlsim give the same response."""

import numpy as np
import pytest
import scipy.signal as sig

from overplot.errors import ModelError
from overplot.lti.deadband import deadband
from overplot.lti.simulate import Stepper, simulate, simulate_cut, simulate_segments
from overplot.lti.statespace import StateSpace

DT_S = 0.025


def random_discrete(seed: int, *, n: int, m: int, p: int, radius: float) -> StateSpace:
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n))
    A *= radius / np.max(np.abs(np.linalg.eigvals(A)))
    return StateSpace(
        A, rng.normal(size=(n, m)), rng.normal(size=(p, n)), rng.normal(size=(p, m)),
        states=[f"x{i}" for i in range(n)], inputs=[f"u{i}_in" for i in range(m)],
        outputs=[f"y{i}_deg" for i in range(p)], dt_s=DT_S,
    )  # fmt: skip


@pytest.mark.parametrize(
    ("n", "m", "p", "radius", "frames"),
    [
        (48, 1, 5, 0.99, 3000),  # the paper's 48th order, stick in, five outputs
        (6, 2, 3, 1.02, 500),  # unstable (an airframe driven by surfaces diverges)
        (3, 1, 1, 0.5, 7),  # shorter than one batch block
        (10, 3, 2, 0.9, 1),  # a single frame
    ],
)
def test_stepper_equals_batch_equals_dlsim(
    n: int, m: int, p: int, radius: float, frames: int
) -> None:
    model = random_discrete(n + m, n=n, m=m, p=p, radius=radius)
    rng = np.random.default_rng(0)
    u = rng.normal(size=(frames, m))
    x0 = rng.normal(size=n)
    _, y_dlsim, x_dlsim = sig.dlsim((model.A, model.B, model.C, model.D, DT_S), u, x0=x0)
    y_dlsim = y_dlsim.reshape(frames, p)
    batch = simulate(model, u, x0=x0)
    stepper = Stepper(model)
    stepper.reset(x0)
    y_step = np.array([stepper.step(u[k]) for k in range(frames)])
    scale = np.abs(y_dlsim).max()
    np.testing.assert_allclose(batch.outputs, y_dlsim, rtol=0, atol=1e-10 * scale)
    np.testing.assert_allclose(y_step, y_dlsim, rtol=0, atol=1e-10 * scale)
    # The state after the last frame, from which a run continues.
    x_final = model.A @ x_dlsim[-1].reshape(n) + model.B @ u[-1]
    np.testing.assert_allclose(batch.final_state, x_final, rtol=1e-9, atol=1e-9 * scale)
    np.testing.assert_allclose(stepper.state, x_final, rtol=1e-9, atol=1e-9 * scale)


def test_batch_in_pieces_continues_where_it_stopped() -> None:
    model = random_discrete(1, n=8, m=1, p=2, radius=0.95)
    u = np.random.default_rng(3).normal(size=(1000, 1))
    whole = simulate(model, u)
    first = simulate(model, u[:377])
    second = simulate(model, u[377:], x0=first.final_state)
    np.testing.assert_allclose(
        np.vstack([first.outputs, second.outputs]), whole.outputs, rtol=1e-10, atol=1e-12
    )


def test_deadband_is_applied_identically_in_stepper_and_batch() -> None:
    model = random_discrete(2, n=5, m=2, p=2, radius=0.9)
    t = np.arange(400) * DT_S
    u = np.column_stack([0.8 * np.sin(2 * np.pi * 0.7 * t), np.cos(t)])
    bands = {"u0_in": 0.25}
    batch = simulate(model, u, deadbands=bands)
    stepper = Stepper(model, deadbands=bands)
    y_step = np.array([stepper.step(row) for row in u])
    shaped = u.copy()
    shaped[:, 0] = deadband(u[:, 0], 0.25)
    _, y_dlsim, _ = sig.dlsim((model.A, model.B, model.C, model.D, DT_S), shaped)
    np.testing.assert_allclose(batch.outputs, y_dlsim, atol=1e-11)
    np.testing.assert_allclose(y_step, y_dlsim, atol=1e-11)


def test_stepper_reset_restarts_from_zero() -> None:
    model = random_discrete(4, n=4, m=1, p=1, radius=0.8)
    stepper = Stepper(model)
    first = [stepper.step([1.0]) for _ in range(5)]
    stepper.reset()
    again = [stepper.step([1.0]) for _ in range(5)]
    np.testing.assert_array_equal(first, again)


def continuous(model: StateSpace) -> StateSpace:
    return StateSpace(model.A, model.B, model.C, model.D, states=model.states,
                      inputs=model.inputs, outputs=model.outputs)  # fmt: skip


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (
            lambda m: simulate(m, np.zeros((5, 3))),
            r"u has shape \(5, 3\) but should be \(frames, 2\)",
        ),
        (lambda m: simulate(m, np.zeros((5, 2)), x0=np.zeros(2)), r"x0 has shape \(2,\)"),
        (lambda m: Stepper(m, deadbands={"u0_in": -1.0}), "deadband of 'u0_in' must be >= 0"),
        (lambda m: Stepper(continuous(m)), "is continuous"),
    ],
)
def test_bad_runs_are_refused(call, message: str) -> None:
    with pytest.raises(ModelError, match=message):
        call(random_discrete(5, n=3, m=2, p=1, radius=0.5))


def test_unknown_deadband_input_names_the_inputs() -> None:
    with pytest.raises(KeyError, match="no input named 'pedal_in'"):
        Stepper(random_discrete(5, n=3, m=2, p=1, radius=0.5), deadbands={"pedal_in": 0.1})


# ``simulate_segments``: every segment of a flight in one lifted run, each from a zero state,
# against ``simulate`` of each segment alone and ``dlsim``.
@pytest.mark.parametrize(("n", "m", "p", "radius"), [(21, 1, 6, 0.99), (4, 2, 5, 1.01)])
@pytest.mark.parametrize("block_frames", [64, 7])
def test_segments_are_each_simulated_alone(
    n: int, m: int, p: int, radius: float, block_frames: int
) -> None:
    model = random_discrete(10 * n + m, n=n, m=m, p=p, radius=radius)
    rng = np.random.default_rng(n)
    L = block_frames
    # empty, a frame, about one block and whole blocks, a long one; in no order of length
    lengths = [5, 0, 1, L - 1, L, L + 1, 3 * L, 0, 40 * L + 3, 2, 9 * L + 5, 1, L]
    segments = [rng.normal(size=(k, m)) for k in lengths]
    deadbands = {model.inputs[0]: 0.3}
    got = simulate_segments(model, segments, deadbands=deadbands, block_frames=L)
    assert [g.shape for g in got] == [(k, p) for k in lengths]
    for u, y in zip(segments, got, strict=True):
        alone = simulate(model, u, deadbands=deadbands, block_frames=L).outputs
        np.testing.assert_allclose(y, alone, rtol=1e-9, atol=1e-9)
    # and an independent implementation, on the longest
    u = segments[8].copy()
    u[:, 0] = deadband(u[:, 0], 0.3)
    system = (model.A, model.B, model.C, model.D, model.dt_s)
    _, reference, _ = sig.dlsim(system, u)
    np.testing.assert_allclose(got[8], reference, rtol=1e-9, atol=1e-9)


def test_no_segments_or_only_empty_ones() -> None:
    model = random_discrete(1, n=3, m=1, p=2, radius=0.5)
    assert simulate_segments(model, []) == []
    assert [y.shape for y in simulate_segments(model, [np.zeros((0, 1))] * 2)] == [(0, 2)] * 2


def test_a_history_cut_is_each_piece_simulated_alone() -> None:
    """``simulate_cut`` (the batch path's: one history, cut at initializes; its own block)."""
    model = random_discrete(7, n=21, m=2, p=6, radius=0.99)
    rng = np.random.default_rng(7)
    u = rng.normal(size=(2000, 2))
    starts = [0, 1, 1, 33, 64, 65, 700, 1999]  # an empty piece, one of a frame, the last one
    deadbands = {model.inputs[1]: 0.2}
    got = simulate_cut(model, u, starts, deadbands=deadbands)
    assert got.shape == (2000, 6)
    for a, b in zip(starts, [*starts[1:], 2000], strict=True):
        alone = simulate(model, u[a:b], deadbands=deadbands).outputs
        np.testing.assert_allclose(got[a:b], alone, rtol=1e-9, atol=1e-9)
