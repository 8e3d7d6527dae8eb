"""A flight file as a ground station exports it: our CSV (read with the csv module, not
overplot) with every channel under a name of the station's (``GS_`` and upper case) and the
time in milliseconds, and the channel map that names them back."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
from numpy.typing import NDArray


def read_columns(run_csv: Path) -> tuple[list[str], NDArray[np.float64]]:
    """Our CSV's header and its numbers."""
    with run_csv.open(newline="") as handle:
        rows = list(csv.reader(handle))
    return rows[0], np.array([[float(v) for v in row] for row in rows[1:]])


def write_columns(path: Path, header: list[str], data: NDArray[np.float64]) -> None:
    lines = [",".join(header)] + [",".join(map(repr, row)) for row in data.tolist()]
    path.write_text("\n".join(lines) + "\n")


def rename(run_csv: Path, out_csv: Path, map_toml: Path) -> None:
    """``run_csv`` under the station's names as ``out_csv``, with its map ``map_toml``."""
    header, data = read_columns(run_csv)
    foreign = data.copy()
    foreign[:, 0] *= 1000.0
    write_columns(out_csv, ["IRIG_MS", *(f"GS_{c.upper()}" for c in header[1:])], foreign)
    entries = "\n".join(f'GS_{c.upper()} = {{ channel = "{c}" }}' for c in header[1:])
    map_toml.write_text(f'[time]\nparameter = "IRIG_MS"\nunit = "ms"\n\n[parameters]\n{entries}\n')
