"""Start values by equation error: the derivatives by regression on the measured states.

Output error is a local search: from a model far from the data (another aircraft's card) it
may wander off or stop without converging. Equation error needs no start: each state
equation ``dx_i/dt = sum_j A_ij x_j + sum_k B_ik u_k`` is a linear regression of the state's
derivative on the measured states and inputs, solved at once by least squares. Its estimates
are biased by the noise on the regressors, so they are where output error starts from, not
the answer (SIDPAC's order, Morelli's ``lesq`` then ``oe``; Klein & Morelli 2006, ch. 5).

The states are taken from the outputs that measure one state each (``beta_deg`` for
``beta_rad``, ...: a row of ``C`` with one entry and no ``D``), smoothed, and differentiated,
both by a local cubic (Savitzky-Golay) over ``SMOOTH_S``. In each equation the held
derivatives' contributions are subtracted from the state's derivative, and each record gets
a constant of its own (its trim and the inputs' biases).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.signal import savgol_filter

from overplot.analysis.parameters import Parameterization
from overplot.analysis.records import Record
from overplot.analysis.response import filled
from overplot.errors import ModelError
from overplot.lti.statespace import FloatArray, StateSpace

SMOOTH_S = 0.1
"""The span of the local cubic that smooths and differentiates the measured states, s:
short against the fastest mode identified (a roll mode of 0.3 s and more, a Dutch roll of
2 s), long against the noise."""
POLYORDER = 3


def measured_states(model: StateSpace, record: Record) -> FloatArray:
    """The model's states in their units from the record's outputs, (frames, states); NaN
    samples (spikes) filled by interpolation."""
    columns = []
    for s, state in enumerate(model.states):
        for o, output in enumerate(model.outputs):
            row = model.C[o]
            alone = np.count_nonzero(row) == 1 and row[s] != 0 and not np.any(model.D[o])
            if alone and output in record.outputs:
                columns.append(filled(record.output(output)[:, None])[:, 0] / row[s])
                break
        else:
            raise ModelError(
                f"equation error needs every state measured: no output of {record.name!r} "
                f"measures {state!r} alone"
            )
    return np.column_stack(columns)


def _smoothed(x: FloatArray, dt_s: float) -> tuple[FloatArray, FloatArray]:
    """The states smoothed and their time derivatives, by a local cubic over ``SMOOTH_S``."""
    window = max(POLYORDER + 2, round(SMOOTH_S / dt_s) | 1)
    window = min(window, x.shape[0] - (1 - x.shape[0] % 2))
    if window <= POLYORDER:
        raise ModelError(f"a record of {x.shape[0]} samples is too short for equation error")
    smooth = savgol_filter(x, window, POLYORDER, axis=0)
    rate = savgol_filter(x, window, POLYORDER, deriv=1, delta=dt_s, axis=0)
    return smooth, rate


def equation_error(
    model: StateSpace, params: Sequence[str], records: Sequence[Record]
) -> dict[str, float]:
    """The named derivatives of a continuous model by equation error over the records.

    Parameters
    ----------
    model
        The continuous model (its held derivatives are subtracted); its inputs must be the
        records' inputs and every state measured by one of its outputs in the records.
    params
        The derivatives to estimate (``aircraft.derivatives`` names).
    records
        Maneuver records (perturbations from trim).

    Returns
    -------
    dict
        Per derivative its least-squares estimate, in the model's units.
    """
    parameterization = Parameterization(model, params)
    smooth, rates, drives = [], [], []
    for record in records:
        x, rate = _smoothed(measured_states(model, record), record.dt_s)
        smooth.append(x)
        rates.append(rate)
        drives.append(record.select(inputs=model.inputs, outputs=()).u)
    values: dict[str, float] = {}
    for row in range(model.order):
        free = [e for e in parameterization.entries if e.row == row]
        if not free:
            continue
        A_held, B_held = np.array(model.A[row]), np.array(model.B[row])
        for e in free:
            (A_held if e.matrix == "A" else B_held)[e.col] = 0.0
        targets, blocks = [], []
        for i, (x, rate, u) in enumerate(zip(smooth, rates, drives, strict=True)):
            targets.append(rate[:, row] - x @ A_held - u @ B_held)
            regressors = [x[:, e.col] if e.matrix == "A" else u[:, e.col] for e in free]
            constants = np.zeros((x.shape[0], len(records)))
            constants[:, i] = 1.0
            blocks.append(np.column_stack([*regressors, constants]))
        solution = np.linalg.lstsq(np.vstack(blocks), np.concatenate(targets), rcond=None)[0]
        values.update({e.name: float(v) for e, v in zip(free, solution, strict=False)})
    return {n: values[n] for n in params}
