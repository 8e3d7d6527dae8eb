"""Setup records as real recorders write them: repeated and unknown attributes are noted,
never a refusal of the file (a Heim GSS-100 gives M-1\\BB\\DLN and V-1\\HDS\\SYS twice)."""

from __future__ import annotations

import datetime as dt
import io

from overplot.telemetry.ch10_reader import Ch10Reader
from overplot.telemetry.tmats import read_tmats

SYNC = 0xEB90
NOON = dt.datetime(2026, 12, 12, 12, 0, 0)


def _recorders_text(ch10) -> bytes:
    """overplot's one-word PCM record, then what the GSS-100 adds: a bus group and a vendor
    group each given twice, a used attribute (the measurement's conversion) given again with
    another value, a vendor code outside Chapter 9's groups and a statement without a code."""
    base = ch10.text(ch10.pcm_tmats([("alpha_deg", 16, "UNS", (0.0, 0.5))]))
    extra = (
        "M-1\\BB\\DLN:BUS-A;\nV-1\\HDS\\SYS:GSS-100;\nM-1\\BB\\DLN:BUS-A;\n"
        "V-1\\HDS\\SYS:GSS-100 rev 2;\nC-1\\DCT:NON;\nZ-1\\HEIM:7;\njust text;\n"
    )
    return base + extra.encode("ascii")


def test_repeated_attributes_keep_the_first_value_and_say_so(ch10) -> None:
    record = read_tmats(_recorders_text(ch10))
    assert record.attributes["M-1\\BB\\DLN"] == "BUS-A"
    assert record.attributes["V-1\\HDS\\SYS"] == "GSS-100"
    assert record.attributes["C-1\\DCT"] == "COE"  # the first, not the later NON
    notes = "\n".join(record.notes)
    assert "M-1\\BB\\DLN is given 2 times (overplot does not read it)" in notes
    assert "V-1\\HDS\\SYS is given 2 times (overplot does not read it)" in notes
    assert "C-1\\DCT is given 2 times: the first value 'COE' is used; 'NON' ignored" in notes
    assert "Z-1\\HEIM" in notes and "'just text'" in notes
    assert len(record.notes) == 5


def test_a_recorders_file_decodes_with_its_notes(ch10) -> None:
    stream = io.BytesIO(
        ch10.setup_packet(_recorders_text(ch10))
        + ch10.time_packet(0, NOON)
        + ch10.pcm_packet([[SYNC, 10], [SYNC, 11]], ipts=[0, 400_000])
    )
    reader = Ch10Reader(stream)
    frames = list(reader)
    # The first C-1\DCT (COE, 0.5 per count) converts, not the repeated NON.
    assert [f.value("alpha_deg") for f in frames] == [5.0, 5.5]
    assert len(reader.tmats_notes) == 5
    assert reader.counters["tmats_notes"] == 5
    assert any("M-1\\BB\\DLN" in note for note in reader.tmats_notes)
    assert reader.input.to_dict()["notes"] == reader.tmats_notes  # replay's input report
