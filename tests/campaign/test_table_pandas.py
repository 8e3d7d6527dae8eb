"""The campaign's Parquet table read back by pandas, as a user reads it (issue 18, point 1):
the same rows as pyarrow's, its columns and their kinds, one row per maneuver, channel and
source, and the nulls (a roll fit's damping ratio) as pandas' missing values."""

from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq


def test_pandas_reads_the_table_pyarrow_wrote(local_run: Path) -> None:
    path = local_run / "campaign.parquet"
    frame = pd.read_parquet(path)
    rows = pq.read_table(path).to_pylist()
    assert len(frame) == len(rows) > 0
    assert list(frame.columns) == list(rows[0])
    assert not frame.duplicated(["flight", "maneuver", "channel", "source"]).any()
    assert set(frame["source"]) >= {"flight", "linear"}
    for column in ("mode_wn_radps", "t_start_s", "mach"):
        assert frame[column].dtype.kind == "f", column
        expected = np.array([np.nan if r[column] is None else r[column] for r in rows])
        np.testing.assert_array_equal(frame[column].to_numpy(dtype=float), expected)
    roll = frame[(frame["mode"] == "roll") & frame["mode_wn_radps"].notna()]
    assert len(roll) > 0 and roll["mode_zeta"].isna().all()


def test_pandas_reads_nulls_and_kinds_of_written_rows(tmp_path: Path) -> None:
    """Without a campaign run: rows as ``campaign.flight`` makes them (a column absent from
    some rows, None for a roll's zeta) give pandas' missing values and float columns."""
    from overplot.campaign.table import write_table

    rows = [
        {"flight": "f1", "maneuver": 1, "source": "flight", "mode_wn_radps": 3.1, "mode_zeta": None},
        {"flight": "f1", "maneuver": 1, "source": "linear", "mode_wn_radps": 3.0, "mode_zeta": 0.4},
        {"flight": "f1", "maneuver": 2, "source": "flight", "L_p": -1.1},
    ]  # fmt: skip
    frame = pd.read_parquet(write_table(rows, tmp_path))
    assert list(frame.columns) == [
        "flight",
        "maneuver",
        "source",
        "mode_wn_radps",
        "mode_zeta",
        "L_p",
    ]
    assert frame["mode_zeta"].isna().tolist() == [True, False, True]
    assert frame["mode_wn_radps"].dtype.kind == "f" and frame["maneuver"].tolist() == [1, 1, 2]
    assert frame["L_p"].iloc[2] == -1.1 and frame["L_p"].iloc[:2].isna().all()
