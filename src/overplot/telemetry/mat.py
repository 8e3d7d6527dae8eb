"""MATLAB ``.mat`` files of frames: one vector per parameter, the time among them.

What ``scipy.io.savemat({"TIME": t, ...})`` or MATLAB's ``save`` of column vectors writes.
Reading gives a ``FrameTable`` through the same checks as CSV and Parquet (``tables``): the
names, the time parameter (``t`` in seconds, or a channel map's ``[time]``), increasing time.
The writer keeps the frames and writes the file when closed (a ``.mat`` file is written whole).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import scipy.io
from numpy.typing import NDArray
from scipy.io.matlab import MatReadError

from overplot.channels import Schema
from overplot.errors import DecodeError
from overplot.telemetry.channel_map import ChannelMap
from overplot.telemetry.closing import Closing
from overplot.telemetry.frame import Frame
from overplot.telemetry.tables import TIME_COLUMN, FrameTable, check_frame, frame_table


def read_mat(path: str | os.PathLike[str], *, channel_map: ChannelMap | None = None) -> FrameTable:
    """Read a ``.mat`` file of frames (variables whose names start ``__`` are MATLAB's own).

    Raises
    ------
    DecodeError
        For a file scipy cannot read, a parameter that is not a vector of numbers, or one
        whose length is not the time's; and as ``tables.frame_table``.
    """
    path = Path(path)
    try:
        raw = scipy.io.loadmat(str(path), squeeze_me=True)
    except (ValueError, OSError, NotImplementedError, IndexError, MatReadError) as exc:
        raise DecodeError(f"{path}: not a MATLAB file scipy can read: {exc}") from None
    vectors = {name: value for name, value in raw.items() if not name.startswith("__")}

    def read(columns: list[str]) -> dict[str, NDArray[np.float64]]:
        out: dict[str, NDArray[np.float64]] = {}
        for name in columns:
            array = np.asarray(vectors[name])
            if array.dtype.kind not in "iuf" or array.ndim > 1:
                raise DecodeError(
                    f"{path}: {name} is {array.dtype} of shape {array.shape}, expected a vector "
                    "of numbers"
                )
            out[name] = array.astype(np.float64).reshape(-1)
        time = columns[0]
        for name, values in out.items():
            if values.size != out[time].size:
                raise DecodeError(
                    f"{path}: {name} has {values.size} samples, {time} {out[time].size}"
                )
        return out

    return frame_table(str(path), list(vectors), read, channel_map)


class MatWriter(Closing):
    """Write frames of ``schema`` to a ``.mat`` file: a column vector ``t`` (s) and one per
    channel, float64 (exact), written when closed."""

    def __init__(self, path: str | os.PathLike[str], schema: Schema) -> None:
        self.schema = schema
        self._path = Path(path)
        self._t: list[float] = []
        self._values: list[NDArray[np.float64]] = []

    def write(self, frame: Frame) -> None:
        check_frame(frame, self.schema, self._t[-1] if self._t else None)
        self._t.append(frame.t_s)
        self._values.append(frame.values)

    def close(self) -> None:
        values = np.array(self._values, dtype=np.float64).reshape(-1, len(self.schema))
        data = {TIME_COLUMN: np.array(self._t, dtype=np.float64)}
        data.update({name: values[:, j] for j, name in enumerate(self.schema.names)})
        scipy.io.savemat(self._path, data, oned_as="column")
