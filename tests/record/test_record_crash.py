"""Recordings: an exact round trip, and a writer killed with SIGKILL reads back to its last flush."""

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np

from overplot.channels import Schema
from overplot.compare.session import PairedFrame
from overplot.record import EventEntry, InitializeEntry, MetaEntry, Recorder, read_recording
from overplot.telemetry.frame import Frame

SCHEMA = Schema.of(["q_dps", "elevator_deg"])


def test_round_trip(tmp_path: Path) -> None:
    recorder = Recorder(tmp_path / "rec", meta=MetaEntry(testpoint="TP"))
    for k in range(100):
        recorder.frame(Frame(k * 0.025, SCHEMA, np.array([k * 1.0, -k / 3]), seq=k))
        recorder.paired(
            PairedFrame(
                k * 0.025,
                1,
                {"q_dps": 0.5 * k},
                {"linear": {"q_dps": 0.4 * k}},
                {"elevator_deg": 2.0},
            ),
            flight=["q_dps"],
            predicted=["q_dps"],
            sources=["linear"],
            surfaces=["elevator_deg"],
        )
    recorder.write(EventEntry("rate_saturation", "elevator_deg", 1.0, 1.2))
    recorder.close()
    rec = read_recording(tmp_path / "rec")
    np.testing.assert_array_equal(rec.frames["t"], np.arange(100) * 0.025)
    np.testing.assert_array_equal(rec.frames["elevator_deg"], -np.arange(100) / 3)
    np.testing.assert_array_equal(rec.frames["seq"], np.arange(100))
    np.testing.assert_array_equal(rec.paired["linear.q_dps"], 0.4 * np.arange(100))
    assert rec.meta.testpoint == "TP" and rec.entries(EventEntry)[0].kind == "rate_saturation"


WRITER = textwrap.dedent("""
    import sys, time
    import numpy as np
    from overplot.channels import Schema
    from overplot.record import InitializeEntry, MetaEntry, Recorder
    from overplot.telemetry.frame import Frame
    schema = Schema.of(["q_dps", "elevator_deg"])
    recorder = Recorder(sys.argv[1], meta=MetaEntry(testpoint="TP"), flush_s=0.1)
    k = 0
    while True:  # until killed
        recorder.frame(Frame(k * 0.025, schema, np.array([k * 2.0, k * 3.0])))
        recorder.write(InitializeEntry(t=k * 0.025, window_s=0.5, trim={"q_dps": k}))
        if k == 20:
            print("started", flush=True)
        k += 1
        time.sleep(0.002)
""")


def test_a_recording_cut_by_kill_9_reads_back_to_its_last_flush(tmp_path: Path) -> None:
    folder = tmp_path / "killed"
    child = subprocess.Popen(
        [sys.executable, "-c", WRITER, str(folder)], stdout=subprocess.PIPE, text=True
    )
    try:
        assert child.stdout is not None and child.stdout.readline().strip() == "started"
        time.sleep(0.8)
    finally:
        os.kill(child.pid, signal.SIGKILL)
        child.wait(timeout=10)
        assert child.stdout is not None
        child.stdout.close()
    rec = read_recording(folder)
    t = rec.frames["t"]
    assert len(t) > 50  # several flushes made it
    np.testing.assert_array_equal(t, np.arange(len(t)) * 0.025)  # whole rows, in order
    np.testing.assert_array_equal(rec.frames["q_dps"], 2.0 * np.arange(len(t)))
    ticks = [e.trim["q_dps"] for e in rec.entries(InitializeEntry)]
    assert ticks == list(range(len(ticks))) and len(ticks) > 50
