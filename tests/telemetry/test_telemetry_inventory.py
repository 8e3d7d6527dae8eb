"""A Chapter 10 file's channels listed as a real recorder (a Heim GSS-100) writes them: time,
PCM, analog, MIL-STD-1553, video and UART channels, a PCM channel whose setup record lists no
measurements, and attributes given twice (listed with notes, never a refusal)."""

from pathlib import Path

import numpy as np
import pytest

from overplot.analysis.inspection import inspect_file
from overplot.telemetry.ch10_packet import read_packets
from overplot.telemetry.ch10_writer import PCM_CHANNEL_ID, TIME_CHANNEL_ID, Ch10Writer
from overplot.telemetry.inventory import NO_MEASUREMENTS, ch10_listing, file_parameters
from overplot.telemetry.sources import open_frames, read_table
from overplot.telemetry.tmats import write_pcm_setup

from .conftest import synthetic_run

RATE_HZ = 40.0

# What the recorder adds to overplot's own record: channels of other types, a second PCM
# stream described without its measurements, and the attributes a GSS-100 repeats.
GSS100 = {
    "R-1\\N": "7",
    "R-1\\TK1-3": "5", "R-1\\DSI-3": "BUS-A", "R-1\\CHE-3": "T", "R-1\\CDT-3": "1553IN",
    "R-1\\TK1-4": "6", "R-1\\DSI-4": "CAM1", "R-1\\CHE-4": "T", "R-1\\CDT-4": "VIDIN",
    "R-1\\TK1-5": "7", "R-1\\DSI-5": "AN1", "R-1\\CHE-5": "T", "R-1\\CDT-5": "ANAIN",
    "R-1\\ACH\\N-5": "1", "R-1\\AMN-5-1": "VOLT1",
    "R-1\\TK1-6": "8", "R-1\\DSI-6": "PCM2", "R-1\\CHE-6": "T", "R-1\\CDT-6": "PCMIN",
    "R-1\\CDLN-6": "LINK2", "P-2\\DLN": "LINK2", "P-2\\F1": "16", "P-2\\MF\\N": "1",
    "R-1\\TK1-7": "9", "R-1\\DSI-7": "UART1", "R-1\\CHE-7": "F", "R-1\\CDT-7": "UARTIN",
}  # fmt: skip
REPEATED = (
    "M-1\\BB\\DLN:BUS-A;\nV-1\\HDS\\SYS:GSS-100;\nM-1\\BB\\DLN:BUS-A;\nV-1\\HDS\\SYS:GSS-100 r2;\n"
)


def recorders_file(path: Path, ch10: type) -> Path:
    """overplot's own recording, its setup record replaced by the recorder's."""
    frames = synthetic_run(80, RATE_HZ)
    plain = path.with_suffix(".plain.ch10")
    with Ch10Writer(frames[0].schema, plain, RATE_HZ) as writer:
        for frame in frames:
            writer.write(frame)
    own = write_pcm_setup(frames[0].schema, time_channel_id=TIME_CHANNEL_ID,
                          pcm_channel_id=PCM_CHANNEL_ID, frame_rate_hz=RATE_HZ)  # fmt: skip
    text = own.replace("R-1\\N:2;\n", "") + ch10.text(GSS100).decode() + REPEATED
    with open(plain, "rb") as stream:
        rest = [packet.raw for _, packet in read_packets(stream)][1:]
    import chapter10.ms1553

    bus = bytes(chapter10.ms1553.MS1553F1(data_type=0x19, channel_id=5))  # the 1553 bus records
    path.write_bytes(ch10.setup_packet(text.encode("ascii")) + bus + b"".join(rest) + bus)
    return path


def test_every_channel_with_its_type_and_whether_it_is_read(tmp_path: Path, ch10: type) -> None:
    listing = ch10_listing(recorders_file(tmp_path / "gss.ch10", ch10))
    channels = {c.channel_id: c for c in listing.channels}
    kinds = {i: c.kind for i, c in channels.items()}
    assert kinds == {TIME_CHANNEL_ID: "time", PCM_CHANNEL_ID: "PCM", 5: "MIL-STD-1553",
                     6: "video", 7: "analog", 8: "PCM", 9: "UART"}  # fmt: skip
    readable = {i for i, c in channels.items() if c.readable}
    assert readable == {TIME_CHANNEL_ID, PCM_CHANNEL_ID}
    assert channels[8].why == NO_MEASUREMENTS
    assert "VOLT1" in channels[7].why  # the analog subchannel has no C group: named
    assert channels[9].why.startswith("disabled")
    assert channels[5].why == "MIL-STD-1553 channels are not read"
    assert channels[PCM_CHANNEL_ID].packets > 0 and channels[5].packets == 2
    assert listing.packet_types["0x19 (MS1553F1)"] == 2
    assert any("M-1\\BB\\DLN is given 2 times" in note for note in listing.notes)
    assert any("V-1\\HDS\\SYS is given 2 times" in note for note in listing.notes)
    frames = synthetic_run(80, RATE_HZ)
    assert list(listing.measurements) == list(frames[0].schema.names)


def test_a_recorders_file_is_inspected_not_refused(tmp_path: Path, ch10: type) -> None:
    path = recorders_file(tmp_path / "gss.ch10", ch10)
    summary = inspect_file(path)
    assert summary.problem is None and summary.samples == 80
    assert summary.period_s == pytest.approx(1 / RATE_HZ, rel=1e-9) and summary.gaps == []
    assert [p.name for p in summary.parameters] == file_parameters(path)
    document = summary.to_dict()["chapter10"]
    assert {c["id"] for c in document["channels"]} == {1, 2, 5, 6, 7, 8, 9}
    notes = list(summary.input.notes)
    assert notes[: len(document["tmats_notes"])] == document["tmats_notes"]
    assert "packets of channels overplot does not read" in notes[-1]


def test_a_recorders_file_is_read_for_replay_and_identify_not_refused(
    tmp_path: Path, ch10: type
) -> None:
    """The engine's and the analysis's readers skip (and say so) the channels overplot does
    not read: the PCM channel's frames all arrive, the bus packets are counted."""
    path = recorders_file(tmp_path / "gss.ch10", ch10)
    expected = synthetic_run(80, RATE_HZ)
    table = read_table(path)
    assert table.t_s.size == len(expected)
    np.testing.assert_allclose(table.values[:, 0], [f.values[0] for f in expected], rtol=1e-6)
    frames = open_frames(path)
    assert len(list(frames)) == len(expected)
    assert sum(frames.input.rejected.values()) == 0
    assert any("2 packets of channels overplot does not read" in n for n in frames.input.notes)
