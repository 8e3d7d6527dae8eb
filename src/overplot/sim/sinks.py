"""Where the simulator's telemetry goes: files (CSV, Parquet, MATLAB, Chapter 10) and live
streams (overplot datagrams, Chapter 10 over UDP), all through the telemetry package's writers."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from overplot.channels import Schema
from overplot.sim.flight import TELEMETRY_CHANNELS
from overplot.telemetry.ch10_udp import UdpSink
from overplot.telemetry.ch10_writer import Ch10Writer
from overplot.telemetry.datagram_sender import DatagramSender
from overplot.telemetry.frame import Frame, float32_exact
from overplot.telemetry.sources import FrameWriter, open_writer


class _Sender:
    def __init__(self, sender: DatagramSender) -> None:
        self.sender = sender

    def write(self, frame: Frame) -> None:
        self.sender.send(frame)

    def close(self) -> None:
        self.sender.close()


TELEMETRY_SCHEMA = Schema.of(TELEMETRY_CHANNELS)


def telemetry_frame(
    t_s: float,
    values: Mapping[str, float],
    *,
    schema: Schema = TELEMETRY_SCHEMA,
    seq: int | None = None,
) -> Frame:
    """One simulator frame as the telemetry carries it: the channels of ``schema`` (the
    demo's by default; a flight's own: ``Schema.of(flight.channels)``), rounded to float32
    (the telemetry's own resolution), so that every path carries identical values."""
    row = np.array([values[c] for c in schema.names], dtype=np.float64)
    return Frame(t_s, schema, float32_exact(row), seq=seq)


def host_port(text: str) -> tuple[str, int]:
    """``HOST:PORT`` -> (host, port), with a message naming what is wrong."""
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ValueError(f"expected HOST:PORT, got {text!r}")
    return host, int(port)


class TelemetrySinks:
    """Every destination of one run; frames are rounded to float32 (the telemetry's own
    resolution) once, so that each path carries the identical values."""

    def __init__(
        self,
        schema: Schema,
        *,
        frame_rate_hz: float,
        out: Path | None = None,
        udp: str | None = None,
        ch10_udp: str | None = None,
    ) -> None:
        self.schema = schema
        self._writers: list[FrameWriter] = []
        if out is not None:  # a file of any kind sources.KINDS knows, by its suffix
            self._writers.append(open_writer(out, schema, frame_rate_hz=frame_rate_hz))
        if udp is not None:
            self._writers.append(_Sender(DatagramSender(schema, *host_port(udp))))
        if ch10_udp is not None:
            self._writers.append(Ch10Writer(schema, UdpSink(*host_port(ch10_udp)), frame_rate_hz))
        self.frames = 0

    def send(self, t_s: float, values: Mapping[str, float]) -> None:
        frame = telemetry_frame(t_s, values, schema=self.schema, seq=self.frames)
        for writer in self._writers:
            writer.write(frame)
        self.frames += 1

    def close(self) -> None:
        for writer in self._writers:
            writer.close()


def truth_path(out: Path) -> Path:
    """Where the truth of a run written to ``out`` goes: ``run.csv`` -> ``run.truth.json``."""
    return out.with_name(out.stem + ".truth.json")


def write_truth(path: Path, truth: Mapping[str, Any]) -> None:
    path.write_text(json.dumps(truth, indent=1) + "\n", encoding="utf-8")
