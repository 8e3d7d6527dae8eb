"""The model validation step: an identified model predicts maneuvers it was not fitted to.

The derivatives are held at the identified values. Per maneuver only what belongs to that
flight and not to the aircraft is estimated: its output biases (the trim taken from its
first half second is off by the noise), and its initial state when asked (a window cut from
the middle of motion). Both enter the response linearly, so one least-squares step on their
exact sensitivities (``response.RecordResponse``) gives them. A model whose simulation
would diverge over a record (the bare short period of an unstable aircraft) is held on the
flight by its measured outputs, as in the estimation (stabilized output error); the check
then says so.

Agreement per output: Theil's U (``prediction.theil_u``) and the rms of the residual, per
maneuver and over all of them (the maneuvers' samples together).
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from rich.console import Console
from rich.table import Table

from overplot.analysis.information import information, noise_covariance, solve
from overplot.analysis.parameters import Parameterization
from overplot.analysis.prediction import theil_u
from overplot.analysis.records import Record
from overplot.analysis.response import RecordResponse, diverges, stabilizing_gain
from overplot.errors import ModelError
from overplot.lti.statespace import FloatArray, StateSpace


@dataclass(frozen=True)
class ChannelCheck:
    """One output's agreement: Theil's U (0 perfect, 1 none) and the residual's rms (the
    output's unit)."""

    tic: float
    rms: float

    def to_dict(self) -> dict[str, float]:
        return {"tic": self.tic, "rms": self.rms}


@dataclass(frozen=True)
class ManeuverCheck:
    name: str
    channels: dict[str, ChannelCheck]
    biases: dict[str, float]


@dataclass(frozen=True)
class Check:
    """The prediction of every maneuver checked: per output over all of them, and per
    maneuver."""

    channels: dict[str, ChannelCheck]
    maneuvers: tuple[ManeuverCheck, ...]
    stabilized: bool

    def to_dict(self) -> dict[str, Any]:
        return {
            "channels": {k: v.to_dict() for k, v in self.channels.items()},
            "maneuvers": [
                {
                    "name": m.name,
                    "channels": {k: v.to_dict() for k, v in m.channels.items()},
                    "biases": m.biases,
                }
                for m in self.maneuvers
            ],
            "stabilized": self.stabilized,
        }

    def table(self) -> Table:
        names = list(self.channels)
        table = Table(title="Check: the identified model predicts other maneuvers (Theil's U, rms)")
        table.add_column("maneuver", justify="left")
        for name in names:
            table.add_column(name, justify="right")
        for m in self.maneuvers:
            table.add_row(m.name, *(_cell(m.channels[n]) for n in names))
        table.add_row("all", *(_cell(self.channels[n]) for n in names), style="bold")
        return table

    def render(self, *, width: int = 110) -> str:
        console = Console(width=width, record=True, file=io.StringIO())
        console.print(self.table())
        if self.stabilized:
            console.print(
                "note: the model diverges over these records; it was held on the flight by "
                "the measured outputs (stabilized), as in the estimation"
            )
        return console.export_text()


def _cell(channel: ChannelCheck) -> str:
    return f"{channel.tic:.3f} ({channel.rms:.3g})"


def _rms(v: FloatArray) -> float:
    v = v[np.isfinite(v)]
    return float(np.sqrt(np.mean(v**2))) if v.size else float("nan")


def check_model(
    model: StateSpace,
    records: Sequence[Record],
    *,
    outputs: Sequence[str] | None = None,
    initial_state: str = "zero",
) -> Check:
    """How well a continuous model predicts maneuver records, derivatives held.

    Parameters
    ----------
    model
        The identified continuous model (``Identification.model``).
    records
        The maneuvers to predict (perturbations from their trims; NaN samples excluded).
    outputs
        The outputs compared (the model's, that the records have, by default).
    initial_state
        ``"zero"`` (each maneuver starts at its trim) or ``"estimate"`` (each one's initial
        state estimated with its biases).
    """
    if not records:
        raise ModelError("no maneuvers to check the model on")
    chosen = tuple(
        o for o in (model.outputs if outputs is None else outputs)
        if all(o in r.outputs for r in records)
    )  # fmt: skip
    if not chosen:
        raise ModelError("the maneuvers checked have none of the model's outputs")
    compared = model.select(outputs=chosen)
    selected = [r.select(inputs=compared.inputs, outputs=chosen) for r in records]
    stabilized = diverges(compared, selected)
    predicted, residuals, maneuvers = [], [], []
    for record in selected:
        # One free derivative, held: RecordResponse needs a parameterization; only the bias
        # (and initial-state) columns of its sensitivities are used.
        parameterization = Parameterization(compared, [_any_derivative(compared)])
        response = RecordResponse(
            parameterization,
            [record],
            gain=stabilizing_gain(compared) if stabilized else None,
            estimate_x0=initial_state == "estimate",
            bias=True,
        )
        vector = np.concatenate([parameterization.values(), np.zeros(response.per_record)])
        y0 = response.outputs(vector)[0]
        weight = np.isfinite(record.z).astype(np.float64)
        residual = np.nan_to_num(record.z) - y0
        S = response.sensitivities(vector, [y0])[0][:, :, 1:]
        M, g = information([S], [weight * residual], [weight], noise_covariance(
            [weight * residual], [weight]))  # fmt: skip
        vector[1:] = solve(M, g)
        y = response.outputs(vector)[0]
        _, _, biases, _ = response.split(vector)
        predicted.append(y)
        residuals.append(record.z - y)
        maneuvers.append(
            ManeuverCheck(
                name=record.name,
                channels={
                    c: ChannelCheck(
                        theil_u(record.z[:, j], y[:, j]), _rms(record.z[:, j] - y[:, j])
                    )
                    for j, c in enumerate(chosen)
                },
                biases=dict(zip(chosen, map(float, biases[0]), strict=True)),
            )
        )
    measured = np.vstack([r.z for r in selected])
    together = np.vstack(predicted)
    channels = {
        c: ChannelCheck(
            theil_u(measured[:, j], together[:, j]), _rms(measured[:, j] - together[:, j])
        )
        for j, c in enumerate(chosen)
    }
    return Check(channels=channels, maneuvers=tuple(maneuvers), stabilized=stabilized)


def _any_derivative(model: StateSpace) -> str:
    """A derivative name of the model (the entry ``A[0, 0]``, by its explicit name)."""
    return f"d({model.states[0]})/d({model.states[0]})"
