"""Running a discrete model: the real-time ``Stepper`` and the batch ``simulate``.

Both compute, for each frame k::

    y[k] = C x[k] + D u'[k],   x[k+1] = A x[k] + B u'[k]

where ``u'`` is the input after the model's deadbands. They give the same numbers to
rounding; the stepper does one frame per call (the 40 Hz loop), the batch a whole history.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from overplot.errors import ModelError
from overplot.lti.deadband import deadband, deadband_scalar
from overplot.lti.statespace import FloatArray, StateSpace


def _deadband_plan(
    model: StateSpace, deadbands: Mapping[str, float] | None
) -> list[tuple[int, float]]:
    plan = []
    for name, half_width in (deadbands or {}).items():
        if not (np.isfinite(half_width) and half_width >= 0.0):
            raise ModelError(f"deadband of {name!r} must be >= 0, got {half_width!r}")
        plan.append((model.input_index(name), float(half_width)))
    return plan


def _require_discrete(model: StateSpace) -> None:
    if model.dt_s is None:
        raise ModelError(f"{model!r} is continuous; discretize it before running it")


def _initial_state(model: StateSpace, x0: ArrayLike | None) -> FloatArray:
    if x0 is None:
        return np.zeros(model.order)
    state = np.array(x0, dtype=np.float64).reshape(-1)
    if state.shape != (model.order,):
        raise ModelError(f"x0 has shape {state.shape} but should be ({model.order},)")
    return state


class Stepper:
    """Steps a discrete model one frame at a time, for the real-time loop.

    The state and the input are kept in one buffer ``z = [x; u]`` so that a frame is a
    single matrix-vector product with ``[[A, B], [C, D]]``: the fewest numpy calls, since at
    48 states the call overhead, not the arithmetic, is what a frame costs.
    """

    def __init__(self, model: StateSpace, *, deadbands: Mapping[str, float] | None = None):
        _require_discrete(model)
        self.model = model
        n, m = model.order, len(model.inputs)
        self._n = n
        self._system = np.ascontiguousarray(np.block([[model.A, model.B], [model.C, model.D]]))
        self._z = np.zeros(n + m)
        self._w = np.zeros(n + len(model.outputs))
        self._deadbands = _deadband_plan(model, deadbands)

    def reset(self, x0: ArrayLike | None = None) -> None:
        """Set the state (zero by default: the trim the perturbations are taken about)."""
        self._z[: self._n] = _initial_state(self.model, x0)

    @property
    def state(self) -> FloatArray:
        return self._z[: self._n].copy()

    def step(self, u: ArrayLike) -> FloatArray:
        """Return ``y[k]`` for the input ``u[k]`` (in ``model.inputs`` order), then advance."""
        n = self._n
        z = self._z
        z[n:] = u
        for index, half_width in self._deadbands:
            z[n + index] = deadband_scalar(float(z[n + index]), half_width)
        np.dot(self._system, z, out=self._w)
        z[:n] = self._w[:n]
        return self._w[n:].copy()


@dataclass(frozen=True)
class BatchResponse:
    """The outputs over a whole input history, shape (frames, outputs), and the state after
    the last frame (to continue from)."""

    outputs: FloatArray
    final_state: FloatArray


def simulate(
    model: StateSpace,
    u: ArrayLike,
    *,
    x0: ArrayLike | None = None,
    deadbands: Mapping[str, float] | None = None,
    block_frames: int = 64,
) -> BatchResponse:
    """Run a discrete model over an input history ``u`` of shape (frames, inputs).

    The history is cut into blocks of ``block_frames`` (the lifted system): within a block the
    response is the block-start state through ``C A^j`` plus a block-Toeplitz convolution with
    the Markov parameters ``D, CB, CAB, ...``; only the block-start states are found by
    recursion. So the work is a few large matrix products and one short Python loop per block
    instead of one per frame.
    """
    _require_discrete(model)
    inputs = np.array(u, dtype=np.float64)
    if inputs.ndim == 1 and len(model.inputs) == 1:
        inputs = inputs.reshape(-1, 1)
    if inputs.ndim != 2 or inputs.shape[1] != len(model.inputs):
        raise ModelError(f"u has shape {inputs.shape} but should be (frames, {len(model.inputs)})")
    for index, half_width in _deadband_plan(model, deadbands):
        inputs[:, index] = deadband(inputs[:, index], half_width)
    state = _initial_state(model, x0)
    frames = inputs.shape[0]
    A, B = model.A, model.B
    n, m, p = model.order, len(model.inputs), len(model.outputs)
    if frames == 0:
        return BatchResponse(np.zeros((0, p)), state)

    L = max(1, min(block_frames, frames))
    blocks = -(-frames // L)
    padded = np.zeros((blocks * L, m))
    padded[:frames] = inputs
    u_blocks = padded.reshape(blocks, L * m)  # row b: u[bL], u[bL+1], ... concatenated
    observe, toeplitz_2d, reach, A_L = _lifted(model, L)

    forced = u_blocks @ reach.T  # (blocks, n)
    starts = np.empty((blocks + 1, n))
    starts[0] = state
    for b in range(blocks):
        starts[b + 1] = A_L @ starts[b] + forced[b]

    outputs = starts[:blocks] @ observe.T + u_blocks @ toeplitz_2d.T
    outputs = outputs.reshape(blocks * L, p)[:frames]

    # The padded tail fed zeros past the last frame; step the final state honestly.
    tail = frames - (blocks - 1) * L
    final = starts[blocks - 1]
    for k in range(tail):
        final = A @ final + B @ inputs[(blocks - 1) * L + k]
    return BatchResponse(np.ascontiguousarray(outputs), final)


def _lifted(model: StateSpace, L: int) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The lifted system of blocks of ``L`` frames: the block-start state to the block's
    outputs (rows ``C A^j``), the block's inputs to its outputs (block-Toeplitz of the Markov
    parameters), its inputs to the next block's start (``A^(L-1-i) B``), and ``A^L``."""
    A, B, C, D = model.A, model.B, model.C, model.D
    n, m, p = model.order, len(model.inputs), len(model.outputs)
    # powers[j] = A^j, j = 0..L
    powers = np.empty((L + 1, n, n))
    powers[0] = np.eye(n)
    for j in range(1, L + 1):
        powers[j] = powers[j - 1] @ A
    observe = (C @ powers[:L]).reshape(L * p, n)  # rows: C A^j
    markov = np.empty((L, p, m))  # markov[i] = D for i = 0, C A^(i-1) B otherwise
    markov[0] = D
    markov[1:] = C @ powers[: L - 1] @ B
    toeplitz = np.zeros((L, p, L, m))
    for j in range(L):
        toeplitz[j, :, : j + 1, :] = markov[j::-1].transpose(1, 0, 2)
    toeplitz_2d = toeplitz.reshape(L * p, L * m)
    # Input to block-end state: sum_i A^(L-1-i) B u[bL+i]
    reach = (powers[L - 1 :: -1] @ B).transpose(1, 0, 2).reshape(n, L * m)
    return observe, toeplitz_2d, reach, powers[L]


def simulate_segments(
    model: StateSpace,
    segments: Sequence[ArrayLike],
    *,
    deadbands: Mapping[str, float] | None = None,
    block_frames: int = 64,
) -> list[FloatArray]:
    """``simulate`` of each input history in ``segments`` from a zero state (each an
    initialize of the engine), all in one lifted run (``simulate_cut``). The outputs, per
    segment."""
    m = len(model.inputs)
    parts = [np.asarray(u, dtype=np.float64).reshape(-1, m) for u in segments]
    sizes = np.array([u.shape[0] for u in parts], dtype=np.int64)
    starts = np.cumsum(sizes) - sizes
    whole = np.concatenate(parts) if parts else np.zeros((0, m))
    y = simulate_cut(model, whole, starts, deadbands=deadbands, block_frames=block_frames)
    return [y[a : a + n].copy() for a, n in zip(starts.tolist(), sizes.tolist(), strict=True)]


def simulate_cut(
    model: StateSpace,
    u: ArrayLike,
    starts: Sequence[int] | np.ndarray[Any, np.dtype[np.int64]],
    *,
    deadbands: Mapping[str, float] | None = None,
    block_frames: int = 32,
) -> FloatArray:
    """``simulate`` of each piece of one input history ``u`` (frames, inputs) cut at the
    frames ``starts`` (in order, the first 0; each an initialize of the engine), each from a
    zero state, in one lifted run: each piece is padded to whole blocks and the block-start
    state is zero at its first block. The outputs (frames, outputs). Blocks of 32 frames,
    not ``simulate``'s 64: the pieces are many and short, and the block-Toeplitz products,
    the most of the work, grow with the block."""
    _require_discrete(model)
    m, p = len(model.inputs), len(model.outputs)
    L = block_frames
    inputs = np.array(u, dtype=np.float64).reshape(-1, m)
    frames = inputs.shape[0]
    first = np.asarray(starts, dtype=np.int64)
    sizes = np.diff(np.append(first, frames))
    counts = -(-sizes // L)  # each piece's blocks
    at = int(counts.sum())
    if not at:
        return np.zeros((0, p))
    for index, half_width in _deadband_plan(model, deadbands):
        inputs[:, index] = deadband(inputs[:, index], half_width)
    first_block = np.cumsum(counts) - counts
    piece = np.repeat(np.arange(sizes.size), sizes)
    place = (first_block * L - first)[piece] + np.arange(frames)  # each frame, padded
    source = np.full(at * L, frames)  # each padded frame's input row: the last, zero
    source[place] = np.arange(frames)
    # rows by ``take``, not fancy indexing: the same rows, a third of the time
    padded = np.take(np.vstack([inputs, np.zeros((1, m))]), source, axis=0)
    u_blocks = padded.reshape(at, L * m)
    observe, toeplitz_2d, reach, A_L = _lifted(model, L)
    forced = u_blocks @ reach.T
    block_starts = _block_starts(A_L, forced, first_block, counts)
    outputs = (block_starts @ observe.T + u_blocks @ toeplitz_2d.T).reshape(at * L, p)
    kept: FloatArray = np.take(outputs, place, axis=0)
    return kept


def _block_starts(
    a_l: FloatArray,
    forced: FloatArray,
    first: np.ndarray[Any, np.dtype[np.int64]],
    counts: np.ndarray[Any, np.dtype[np.int64]],
) -> FloatArray:
    """Each block's start state (rows of ``forced``: each block's inputs to its end state),
    the blocks of segment ``s`` being ``first[s]`` .. ``+ counts[s]``, each from zero: the
    recursion ``x <- A^L x + forced`` of every segment at once, one step a block of the
    longest, not one a block of the flight."""
    starts = np.zeros(forced.shape)
    order = np.argsort(-counts, kind="stable")  # the segments still running: a prefix
    first, counts = first[order], counts[order]
    state = np.zeros((first.size, forced.shape[1]))
    for j in range(int(counts.max()) if counts.size else 0):
        running = int(np.count_nonzero(counts > j))
        rows = first[:running] + j
        starts[rows] = state[:running]
        state[:running] = state[:running] @ a_l.T + forced[rows]
    return starts
