"""What an identification found: estimates, their uncertainty, and which derivatives moved.

Two uncertainties are kept per parameter. ``cramer_rao`` is the conventional Cramér-Rao
bound, ``sqrt(diag(M^-1))`` with the information matrix ``M = sum S^T R^-1 S`` (Klein &
Morelli, *Aircraft System Identification*, AIAA 2006, ch. 6): right when the residuals are
white. They never quite are (model-structure error, the flight's own small nonlinearities),
and then that bound is too small by a factor of typically 2 to 5. ``std`` is the standard
error corrected for the residuals' measured autocorrelation (Morelli & Klein, "Determining
the accuracy of maximum likelihood parameter estimates with colored residuals", NASA
CR-194893, 1994; Klein & Morelli 2006, ch. 6). ``bound_2sigma`` is ``2 std``.
"""

from __future__ import annotations

import io
import json
import math
from dataclasses import dataclass, field
from typing import Any

from rich.console import Console
from rich.table import Table

MOVED_RELATIVE = 0.05
"""A derivative "moved" when its change exceeds its 2-sigma bound and this fraction of its
initial value: statistically significant and large enough to matter to an overplot."""
POORLY_DETERMINED = 0.5
"""A parameter whose standard error exceeds this fraction of its estimate is reported as not
determined by the data (and never as moved: the records cannot say it is wrong)."""
CORRELATED = 0.9
"""Two estimates whose correlation exceeds this in magnitude are named as a pair the records
do not tell apart (Klein & Morelli 2006, ch. 6: above about 0.9 a pair's estimates trade one
for the other along a valley of the cost)."""


def poorly_determined(value: float, std: float) -> bool:
    """Whether an estimate's standard error exceeds ``POORLY_DETERMINED`` of its size (an
    estimate the records cannot resolve, ``std`` infinite, is not judged here)."""
    return math.isfinite(std) and std > POORLY_DETERMINED * abs(value)


@dataclass(frozen=True)
class Estimate:
    """The result of ``output_error.estimate``.

    Attributes
    ----------
    names
        The estimated derivatives, in order.
    values, initial, std, cramer_rao
        Per derivative: the estimate, the model's value it started from, the standard error
        (colored-residual corrected) and the conventional Cramér-Rao bound, all in the
        derivative's own units (the continuous model's: rad/s^2 per rad, 1/s, ...).
    correlation
        Correlation coefficients between the estimates, ``correlation[a][b]``.
    converged, iterations, cost
        Whether the convergence tests passed, the Gauss-Newton iterations taken, and the
        final cost ``1/2 sum v^T R^-1 v``.
    outputs, residual_rms
        The outputs compared and the rms of the final residuals per output, in the output's
        unit (with the measurement-noise covariance ``R``, these are one number).
    biases, initial_states
        Per record: the output biases (output units) and initial states (state units), as
        estimated or as held.
    start, start_reason
        Where output error started: ``"card"`` (the model's values) or ``"equation
        error"`` (``analysis.equation_error``), and why ("" from the card).
    input_biases
        Per record: the estimated input biases (input units; ``u - b_u`` drove the model),
        the held ones left out (the notes say why).
    records, frames, excluded
        The records' names, their samples (frames), and the output samples excluded (NaN:
        spikes, gaps; one per output and frame).
    stabilized
        Whether the measured outputs were fed back to hold an unstable model (the
        stabilized output-error method).
    """

    names: tuple[str, ...]
    values: dict[str, float]
    initial: dict[str, float]
    std: dict[str, float]
    cramer_rao: dict[str, float]
    correlation: dict[str, dict[str, float]]
    converged: bool
    iterations: int
    cost: float
    outputs: tuple[str, ...]
    residual_rms: dict[str, float]
    biases: list[dict[str, float]]
    initial_states: list[dict[str, float]]
    records: tuple[str, ...]
    frames: int
    excluded: int
    stabilized: bool
    notes: tuple[str, ...] = field(default=())
    input_biases: list[dict[str, float]] = field(default_factory=list)
    start: str = "card"
    start_reason: str = ""

    def bound_2sigma(self, name: str) -> float:
        return 2.0 * self.std[name]

    def change(self, name: str) -> float:
        return self.values[name] - self.initial[name]

    def poorly_determined(self) -> tuple[str, ...]:
        """The derivatives these records determine poorly (``POORLY_DETERMINED``)."""
        return tuple(n for n in self.names if poorly_determined(self.values[n], self.std[n]))

    def determined(self, name: str) -> bool:
        """Whether these records determine the derivative: resolved (a finite bound) and not
        poorly determined."""
        std = self.std[name]
        return math.isfinite(std) and not poorly_determined(self.values[name], std)

    def moved(self, *, relative: float = MOVED_RELATIVE) -> tuple[str, ...]:
        """The derivatives whose change exceeds both the 2-sigma bound and ``relative`` of
        the initial value (``MOVED_RELATIVE``), and that the records determine well: the
        ones the model has wrong. None when the fit did not converge (its estimates are
        where the iterations stopped, not where the data put them)."""
        if not self.converged:
            return ()
        poor = self.poorly_determined()
        return tuple(
            n
            for n in self.names
            if abs(self.change(n)) > self.bound_2sigma(n)
            and abs(self.change(n)) > relative * abs(self.initial[n])
            and n not in poor
        )

    def correlated(self, *, above: float = CORRELATED) -> tuple[tuple[str, str, float], ...]:
        """The pairs of estimates correlated beyond ``above`` in magnitude (``CORRELATED``),
        with their correlation coefficient, in the order of ``names``."""
        return tuple(
            (a, b, self.correlation[a][b])
            for i, a in enumerate(self.names)
            for b in self.names[i + 1 :]
            if abs(self.correlation[a][b]) > above
        )

    def correlated_line(self) -> str | None:
        """One line naming the correlated pairs, or None when there are none."""
        pairs = self.correlated()
        if not pairs:
            return None
        named = "; ".join(f"{a} and {b} are correlated ({r:.2f})" for a, b, r in pairs)
        return f"{named}: these maneuvers do not tell them apart"

    def verdict(self) -> str:
        """One line: which derivatives the flight says are wrong, and which it cannot say;
        no verdict at all from a fit that did not converge."""
        if not self.converged:
            plural = "" if self.iterations == 1 else "s"
            return f"no verdict: the fit did not converge in {self.iterations} iteration{plural}"
        moved, poor = self.moved(), self.poorly_determined()
        line = "derivatives the flight says are wrong: " + (", ".join(moved) or "none")
        if poor:
            line += f"; poorly determined, not judged: {', '.join(poor)}"
        return line

    # -- presentation ----------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        return {
            "format": "overplot-identification",
            "version": 1,
            "method": "output error, Gauss-Newton / Levenberg-Marquardt (Klein & Morelli "
            "2006, ch. 6)" + (", stabilized" if self.stabilized else ""),
            "parameters": {
                n: {
                    "initial": self.initial[n],
                    "estimate": self.values[n],
                    "change": self.change(n),
                    "std": self.std[n],
                    "cramer_rao": self.cramer_rao[n],
                    "bound_2sigma": self.bound_2sigma(n),
                    "moved": n in self.moved(),
                }
                for n in self.names
            },
            "estimates": {
                n: {
                    "value": self.values[n],
                    "initial": self.initial[n],
                    "bound_2sigma": self.bound_2sigma(n),
                }
                for n in self.names
            },
            "moved": list(self.moved()),
            "poorly_determined": list(self.poorly_determined()),
            "correlation": self.correlation,
            "correlated": [list(pair) for pair in self.correlated()],
            "converged": self.converged,
            "iterations": self.iterations,
            "cost": self.cost,
            "outputs": list(self.outputs),
            "residual_rms": self.residual_rms,
            "biases": self.biases,
            "input_biases": self.input_biases,
            "initial_states": self.initial_states,
            "records": list(self.records),
            "frames": self.frames,
            "excluded": self.excluded,
            "stabilized": self.stabilized,
            "notes": list(self.notes),
            "start": self.start,
            "start_reason": self.start_reason or None,
        }

    def to_json(self, **extra: Any) -> str:
        """``to_dict`` and the ``extra`` fields (``check``, null unless given) as JSON; a
        bound that is infinite (a derivative the records cannot resolve) is written as
        null."""
        document = {**self.to_dict(), "check": None, **extra}
        return json.dumps(_finite(document), indent=1, allow_nan=False) + "\n"

    def table(self) -> Table:
        """A rich table: one row per derivative, the moved ones marked."""
        moved = set(self.moved())
        title = (
            f"Output-error estimates ({len(self.records)} record(s), {self.frames} samples, "
            f"{'converged' if self.converged else 'NOT converged'} in {self.iterations} "
            "iterations)"
        )
        table = Table(title=title)
        for header in ("derivative", "model", "estimate", "change", "2-sigma", "std/|est|",
                       "CR bound", "moved"):  # fmt: skip
            table.add_column(header, justify="left" if header == "derivative" else "right")
        for n in self.names:
            relative = self.std[n] / abs(self.values[n]) if self.values[n] else float("inf")
            table.add_row(
                n,
                f"{self.initial[n]:.5g}",
                f"{self.values[n]:.5g}",
                f"{self.change(n):+.3g} ({_percent(self.change(n), self.initial[n])})",
                f"{self.bound_2sigma(n):.2g}",
                f"{100 * relative:.1f} %",
                f"{self.cramer_rao[n]:.2g}",
                "<<" if n in moved else "",
            )
        return table

    def render(self, *, width: int = 110) -> str:
        """The table and the residuals as plain text (for a terminal or a log)."""
        console = Console(width=width, record=True, file=io.StringIO())
        console.print(self.table())
        residuals = ", ".join(f"{k} {v:.3g}" for k, v in self.residual_rms.items())
        console.print(f"residual rms: {residuals}")
        if any(self.input_biases):
            biases = "; ".join(
                f"{record}: " + ", ".join(f"{k} {v:+.3g}" for k, v in b.items())
                for record, b in zip(self.records, self.input_biases, strict=True)
            )
            console.print(f"input biases: {biases}")
        for note in self.notes:
            console.print(f"note: {note}")
        return console.export_text()


def _finite(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _percent(change: float, initial: float) -> str:
    return f"{100 * change / initial:+.0f} %" if initial else "n/a"
