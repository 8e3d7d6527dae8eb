"""``serve --ch10-udp PORT --map M``: a Chapter 10 stream whose TMATS names its measurements
the ground station's way reaches the display as overplot's channels (``server/run.py``)."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from overplot.bank.bank import ModelBank
from overplot.channels import Schema
from overplot.pool import DataPool
from overplot.server.app import create_app
from overplot.server.run import ServerThread
from overplot.telemetry.ch10_udp import UdpSink
from overplot.telemetry.ch10_writer import Ch10Writer
from overplot.telemetry.channel_map import ChannelMap
from overplot.telemetry.frame import Frame
from overplot.telemetry.sources import TelemetryIn

STATION = Schema.of(["aoa_rad", "qrate_radps"])  # the station's measurement names


def test_the_map_renames_a_chapter_10_stream(bank: ModelBank, tmp_path: Path) -> None:
    (tmp_path / "m.toml").write_text(
        '[parameters]\naoa_rad = { channel = "alpha_deg", from_unit = "rad" }\n'
        'qrate_radps = { channel = "q_dps", from_unit = "radps" }\n'
    )
    pool: DataPool[Frame] = DataPool()
    app = create_app(bank=bank, frames=pool, operator_token="ch10-map-token", report_dir=tmp_path)
    server = ServerThread(
        app,
        host="127.0.0.1",
        port=0,
        telemetry=TelemetryIn(ch10_udp_port=0, channel_map=ChannelMap.load(tmp_path / "m.toml")),
    ).start()
    try:
        assert server.server is not None
        sink = UdpSink(*server.server.udp_address("ch10-udp"))
        writer = Ch10Writer(STATION, sink, 40.0)
        sent = [0.1 * np.sin(0.5 * k) for k in range(40)]
        for k, value in enumerate(sent):
            writer.write(Frame(k * 0.025, STATION, np.array([value, 2 * value])))
        writer.close()
        deadline = time.monotonic() + 10
        while len(pool.history()) < 30 and time.monotonic() < deadline:
            time.sleep(0.05)
        frames = pool.history()
        assert len(frames) >= 30
        assert all(f.schema.names == ("alpha_deg", "q_dps") for f in frames)
        for frame in frames:  # float32 on the wire: to its resolution (1e-8 rad), in degrees
            k = round(frame.t_s / 0.025)
            assert abs(frame.values[0] - np.degrees(sent[k])) < 1e-5
            assert abs(frame.values[1] - np.degrees(2 * sent[k])) < 1e-5
    finally:
        server.stop()
