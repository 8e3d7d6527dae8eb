"""Done-when of issue 5: one run of frames, five ways in, identical frames out.

The same run goes as overplot datagrams over UDP on 127.0.0.1, as a Chapter 10 file written
and read back, as Chapter 10 over UDP on 127.0.0.1 (segmented setup records included), and
as CSV, Parquet and MATLAB files replayed; every path must give back every frame with the same time,
channels and values, bit for bit.
"""

from __future__ import annotations

import asyncio
import datetime as dt
from pathlib import Path

import pytest

from overplot.pool import DataPool
from overplot.telemetry.ch10_reader import read_ch10
from overplot.telemetry.ch10_udp import Ch10UdpStream, UdpSink
from overplot.telemetry.ch10_writer import Ch10Writer
from overplot.telemetry.datagram_sender import DatagramSender
from overplot.telemetry.datagram_stream import DatagramStream
from overplot.telemetry.frame import Frame
from overplot.telemetry.receiver import StreamDecoder, open_udp_receiver
from overplot.telemetry.replay import VirtualClock, replay
from overplot.telemetry.sources import open_frames, open_writer

RATE_HZ = 40.0
DAY = dt.date(2026, 12, 12)


async def _receive(decoder: StreamDecoder, run: list[Frame], send) -> tuple[list[Frame], dict]:
    pool: DataPool[Frame] = DataPool()
    subscription = pool.subscribe(maxsize=len(run))
    receiver = await open_udp_receiver(decoder, pool.publish)
    try:
        await send(*receiver.local_address)
        frames = [await asyncio.wait_for(subscription.get(), timeout=5.0) for _ in run]
    finally:
        receiver.close()
    return frames, receiver.counters


async def _via_datagrams(run: list[Frame]) -> list[Frame]:
    async def send(host: str, port: int) -> None:
        with DatagramSender(run[0].schema, host, port) as sender:
            for frame in run:
                sender.send(frame)
                await asyncio.sleep(0)  # let the receiver read: a socket buffer is finite

    frames, counters = await _receive(DatagramStream(), run, send)
    assert counters["frames"] == len(run) and counters["announcements"] >= 1
    return frames


async def _via_ch10_udp(run: list[Frame]) -> list[Frame]:
    async def send(host: str, port: int) -> None:
        sink = UdpSink(host, port, mtu_bytes=512)  # small, so the setup record is segmented
        with Ch10Writer(run[0].schema, sink, RATE_HZ, date=DAY) as writer:
            for frame in run:
                writer.write(frame)
                await asyncio.sleep(0)

    frames, counters = await _receive(Ch10UdpStream(), run, send)
    assert counters["frames"] == len(run)
    assert "setup_changes" not in counters  # the repeated setup record is recognised as the same
    return frames


async def _via_table(run: list[Frame], path: Path) -> list[Frame]:
    writer = open_writer(path, run[0].schema, frame_rate_hz=RATE_HZ)
    for frame in run:
        writer.write(frame)
    writer.close()
    clock = VirtualClock()
    frames = [frame async for frame in replay(open_frames(path), speed=1.0, clock=clock)]
    assert clock.slept_s == pytest.approx(run[-1].t_s - run[0].t_s)  # paced at 1x
    return frames


def _via_ch10_file(run: list[Frame], path: Path) -> list[Frame]:
    with Ch10Writer(run[0].schema, path, RATE_HZ, date=DAY) as writer:
        for frame in run:
            writer.write(frame)
    return read_ch10(path)


def test_one_run_arrives_identical_by_every_path(run_generator, tmp_path: Path) -> None:
    run = run_generator(n_frames=200, rate_hz=RATE_HZ)
    received = {
        "overplot datagrams over UDP": asyncio.run(_via_datagrams(run)),
        "Chapter 10 file": _via_ch10_file(run, tmp_path / "run.ch10"),
        "Chapter 10 over UDP": asyncio.run(_via_ch10_udp(run)),
        "CSV replay": asyncio.run(_via_table(run, tmp_path / "run.csv")),
        "Parquet replay": asyncio.run(_via_table(run, tmp_path / "run.parquet")),
        "MATLAB replay": asyncio.run(_via_table(run, tmp_path / "run.mat")),
    }
    for path, frames in received.items():
        assert len(frames) == len(run), path
        for sent, got in zip(run, frames, strict=True):
            assert got.schema == sent.schema, path
            assert got.same_sample(sent), f"{path}: sent {sent}, got {got}"
