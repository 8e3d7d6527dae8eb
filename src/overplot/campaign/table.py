"""The campaign table: one Parquet file, one row per maneuver, channel and source (``flight``,
``linear``, ``nonlinear``), tidy columns with their units in their names (docs/campaign.md,
"The table"); pandas (``pandas.read_parquet``), pyarrow and MATLAB (``parquetread``) read it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from overplot.paths import write_file

TABLE_NAME = "campaign.parquet"


def to_table(rows: Sequence[Mapping[str, Any]]) -> pa.Table:
    """The rows as one table: every column any row has (absent: null), in first-seen order."""
    columns = list(dict.fromkeys(k for row in rows for k in row))
    return pa.table({c: pa.array([row.get(c) for row in rows]) for c in columns})


def write_table(rows: Sequence[Mapping[str, Any]], out: Path) -> Path:
    """Write the campaign table into the folder ``out``, whole or not at all."""
    table = to_table(rows)
    return write_file(
        out / TABLE_NAME, lambda partial: pq.write_table(table, partial), replace=True
    )


def read_rows(path: Path) -> list[dict[str, Any]]:
    """A campaign table read back as rows."""
    rows: list[dict[str, Any]] = pq.read_table(path).to_pylist()
    return rows
