"""The model's response over maneuver records, and its sensitivities to the parameters.

For the parameters ``theta`` (named derivatives), and per record its initial state ``x0``,
output biases ``b`` and input biases ``b_u``, the predicted outputs are::

    u' = u - b_u
    dx/dt = A(theta) x + B(theta) u' + K (z - b - C x - D u'),   x(t0) = x0
    y_hat = C x + D u' + b

``b_u`` is how far a measured input's zero is off the trim the record's perturbations were
taken from (the mean of a short quiet stretch, itself off by the noise and any drift): left
out, the model answers it with a slow drift that a derivative must otherwise explain
(Klein & Morelli 2006, ch. 6; Jategaonkar 2006, ch. 4, "bias parameters").

with the inputs (and the measurements ``z`` the gain ``K`` feeds back) joined linearly
between samples (``hold.triangle_hold``). Without stabilization ``K = 0``: the plain output
error model. With it, the fed-back measurements hold an unstable airframe (the demo's short
period) on the flight's trajectory, so that its simulation does not diverge over a record;
this is the stabilized output-error method (Jategaonkar, *Flight Vehicle System
Identification*, AIAA 2006, ch. 9, unstable aircraft), with ``K`` fixed while the
sensitivities are taken.

Sensitivities to ``theta`` are forward differences of simulated outputs (one simulation per
parameter, Klein & Morelli, *Aircraft System Identification*, AIAA 2006, ch. 6); those to
``x0``, ``b`` and ``b_u``, in which the response is linear, are exact.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.signal import place_poles

from overplot.analysis.hold import hold_inputs, triangle_hold
from overplot.analysis.parameters import Parameterization
from overplot.analysis.records import Record
from overplot.errors import ModelError
from overplot.lti.simulate import simulate
from overplot.lti.statespace import FloatArray, StateSpace

RELATIVE_STEP = 1e-6
"""Finite-difference step relative to a parameter's magnitude (the response is smooth in
the parameters, so truncation and rounding errors balance near the square root of eps)."""
STEP_FLOOR = 1e-9
"""The step of a parameter that is zero (in its own units)."""


def diverges(model: StateSpace, records: Sequence[Record]) -> bool:
    """Whether the model has a pole that would grow by more than a factor e over the longest
    record: its simulation driven by measured inputs alone would leave the flight."""
    longest_s = max(float(r.t_s[-1] - r.t_s[0]) for r in records)
    return bool(float(np.max(model.poles().real)) * longest_s > 1.0)


def stabilizing_gain(model: StateSpace) -> FloatArray:
    """An output-injection gain ``K`` that moves each unstable pole of ``model`` to its
    mirror image in the left half plane and leaves the stable poles where they are.

    Mirror-image poles are what the least feedback that stabilizes a system gives (the
    minimum-energy limit of a linear-quadratic design), so the flight data pull the model
    no harder than they must. Shape (states, outputs); ``A - K C`` has the mirrored poles.
    """
    poles = np.linalg.eigvals(model.A)
    target = np.where(poles.real > 0, -poles.real, poles.real) + 1j * poles.imag
    # place_poles needs distinct poles (or repeated no more often than there are outputs);
    # a mirrored pole may land on a stable one.
    for i in range(target.size):
        for j in range(i):
            if abs(target[i] - target[j]) < 1e-6 * max(1.0, abs(target[i])):
                target[i] *= 1.01
    try:
        placed = place_poles(model.A.T, model.C.T, np.real_if_close(target))
    except ValueError as exc:
        raise ModelError(
            f"cannot stabilize the model by feeding back {list(model.outputs)}: {exc}"
        ) from None
    gain: FloatArray = np.asarray(placed.gain_matrix, dtype=np.float64).T
    return gain


class RecordResponse:
    """Predicted outputs and their sensitivities for a parameterized model over records.

    Parameters
    ----------
    parameterization
        The continuous model (its outputs the ones compared) and the free derivatives.
    records
        Records with the model's inputs and outputs (selected and ordered alike), one dt_s.
    gain
        Output-injection gain ``K`` (states x outputs), or None for plain output error. The
        estimator replaces it between iterations (as it does ``R``), never within one.
    estimate_x0, bias
        Whether each record's initial state and output biases are free parameters.
    input_bias
        The inputs whose bias is a free parameter of each record (indices into the model's
        inputs; none by default).
    """

    def __init__(
        self,
        parameterization: Parameterization,
        records: Sequence[Record],
        *,
        gain: FloatArray | None,
        estimate_x0: bool,
        bias: bool,
        input_bias: Sequence[int] = (),
    ) -> None:
        self.parameterization = parameterization
        self.records = tuple(records)
        self.gain = gain
        model = parameterization.model
        self.dt_s = self.records[0].dt_s
        self.n_states = model.order
        self.n_outputs = len(model.outputs)
        self.n_theta = len(parameterization.names)
        self.input_bias = tuple(input_bias)
        self.n_inputs = len(model.inputs)
        self.per_record = (
            (self.n_states if estimate_x0 else 0)
            + (self.n_outputs if bias else 0)
            + len(self.input_bias)
        )
        self.estimate_x0 = estimate_x0
        self.bias = bias
        # What the gain feeds back: the measurements, gaps (NaN) filled by interpolation.
        self._fed_back = [filled(r.z) for r in self.records]

    @property
    def n_params(self) -> int:
        return self.n_theta + self.per_record * len(self.records)

    def split(
        self, vector: FloatArray
    ) -> tuple[FloatArray, list[FloatArray], list[FloatArray], list[FloatArray]]:
        """``(theta, x0, output biases, input biases)``, the last three per record, from the
        full parameter vector (an input bias held is zero)."""
        theta = vector[: self.n_theta]
        x0s, biases, input_biases = [], [], []
        offset = self.n_theta
        for _ in self.records:
            if self.estimate_x0:
                x0s.append(vector[offset : offset + self.n_states])
                offset += self.n_states
            else:
                x0s.append(np.zeros(self.n_states))
            if self.bias:
                biases.append(vector[offset : offset + self.n_outputs])
                offset += self.n_outputs
            else:
                biases.append(np.zeros(self.n_outputs))
            held = np.zeros(self.n_inputs)
            held[list(self.input_bias)] = vector[offset : offset + len(self.input_bias)]
            offset += len(self.input_bias)
            input_biases.append(held)
        return theta, x0s, biases, input_biases

    def discrete(self, theta: FloatArray) -> StateSpace:
        """The triangle-hold model at ``theta``; inputs ``u`` then the fed-back ``z``."""
        A, B = self.parameterization.matrices(theta)
        model = self.parameterization.model
        C, D = model.C, model.D
        if self.gain is None:
            continuous = StateSpace(
                A, B, C, D, states=model.states, inputs=model.inputs, outputs=model.outputs
            )
        else:
            K = self.gain
            continuous = StateSpace(
                A - K @ C,
                np.hstack([B - K @ D, K]),
                C,
                np.hstack([D, np.zeros((len(model.outputs), len(model.outputs)))]),
                states=model.states,
                inputs=[*model.inputs, *(f"{name}.fed_back" for name in model.outputs)],
                outputs=model.outputs,
            )
        return triangle_hold(continuous, self.dt_s)

    def _drive(self, index: int, bias: FloatArray, input_bias: FloatArray) -> FloatArray:
        u = self.records[index].u - input_bias
        if self.gain is None:
            return u
        return np.hstack([u, self._fed_back[index] - bias])

    def _run(self, discrete: StateSpace, drive: FloatArray, x0: FloatArray | None) -> FloatArray:
        """Simulate, inputs and fed-back measurements alike joined linearly between samples.

        (Holding the fed-back measurements over each interval instead, which would keep a
        sample's own noise out of its prediction, lags them by half a sample, and that
        biases the pitch damping of the demo by 30 % where the linear join biases it by 8 %.)
        """
        return simulate(discrete, hold_inputs(drive), x0=x0).outputs

    def outputs(self, vector: FloatArray) -> list[FloatArray]:
        """The predicted outputs ``y_hat`` of every record, each (frames, outputs)."""
        theta, x0s, biases, input_biases = self.split(vector)
        discrete = self.discrete(theta)
        return [
            self._run(discrete, self._drive(i, b, bu), x0) + b
            for i, (x0, b, bu) in enumerate(zip(x0s, biases, input_biases, strict=True))
        ]

    def sensitivities(self, vector: FloatArray, predicted: list[FloatArray]) -> list[FloatArray]:
        """d y_hat / d parameter for every record, each (frames, outputs, n_params)."""
        theta = vector[: self.n_theta]
        frames = [r.frames for r in self.records]
        sens = [np.zeros((f, self.n_outputs, self.n_params)) for f in frames]
        for k in range(self.n_theta):
            step = RELATIVE_STEP * max(abs(float(theta[k])), STEP_FLOOR / RELATIVE_STEP)
            moved = vector.copy()
            moved[k] += step
            for i, y in enumerate(self.outputs(moved)):
                sens[i][:, :, k] = (y - predicted[i]) / step
        discrete = self.discrete(theta)
        n_drive = len(discrete.inputs) // 2  # the triangle hold takes each input twice
        offset = self.n_theta
        for i, record in enumerate(self.records):
            quiet = np.zeros((record.frames, n_drive))
            if self.estimate_x0:
                for s in range(self.n_states):
                    unit = np.zeros(self.n_states)
                    unit[s] = 1.0
                    sens[i][:, :, offset + s] = self._run(discrete, quiet, unit)
                offset += self.n_states
            if self.bias:
                for j in range(self.n_outputs):
                    column = np.zeros((record.frames, self.n_outputs))
                    column[:, j] = 1.0
                    if self.gain is not None:
                        # The bias is taken off what is fed back, too.
                        drive = quiet.copy()
                        drive[:, self.n_inputs + j] = -1.0
                        column += self._run(discrete, drive, None)
                    sens[i][:, :, offset + j] = column
                offset += self.n_outputs
            for k, j in enumerate(self.input_bias):
                drive = quiet.copy()
                drive[:, j] = -1.0  # the model is driven by u - b_u
                sens[i][:, :, offset + k] = self._run(discrete, drive, None)
            offset += len(self.input_bias)
        return sens


def filled(z: FloatArray) -> FloatArray:
    """The samples with NaN gaps filled by linear interpolation (held at the ends)."""
    out = np.array(z)
    index = np.arange(out.shape[0])
    for j in range(out.shape[1]):
        bad = ~np.isfinite(out[:, j])
        if np.all(bad):
            raise ModelError(f"output {j} of a record has no finite sample")
        if np.any(bad):
            out[bad, j] = np.interp(index[bad], index[~bad], out[~bad, j])
    return out
