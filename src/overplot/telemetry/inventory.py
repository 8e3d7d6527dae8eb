"""What a file holds before anything is read from it: its parameters by name, and for a
Chapter 10 recording every channel of its setup record with its data type and whether
overplot can read it (``overplot inspect``).

The readers (``sources``) take only the parameters a map names; this lists them all, mapped
or not, so a user can write the map. A Chapter 10 listing reads the setup record tolerantly
(``tmats.read_tmats``: its notes are shown, never a refusal) and counts each channel's
packets, so a channel described but never recorded (or recorded but not described) shows.
"""

from __future__ import annotations

import os
import re
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq
import scipy.io

from overplot.errors import DecodeError
from overplot.telemetry.ch10_bodies import setup_text
from overplot.telemetry.ch10_layout import R_CHANNEL, PcmLayout, Setup, setup_from_tmats
from overplot.telemetry.ch10_packet import TYPE_SETUP, read_packets, type_name
from overplot.telemetry.sources import file_kind
from overplot.telemetry.tables import csv_parameters
from overplot.telemetry.tmats import read_tmats

CHANNEL_TYPES = {
    "TIMEIN": "time", "PCMIN": "PCM", "ANAIN": "analog", "1553IN": "MIL-STD-1553",
    "429IN": "ARINC 429", "VIDIN": "video", "UARTIN": "UART", "ETHIN": "Ethernet",
    "DISIN": "discrete", "MSGIN": "message", "IMGIN": "image", "PAKIN": "parallel",
    "1394IN": "IEEE 1394", "CANIN": "CAN bus", "TSPIIN": "TSPI", "FCIN": "fibre channel",
}  # fmt: skip
"""TMATS channel data types (R-x\\CDT, IRIG 106 Chapter 9) by the names users know."""
READ_TYPES = frozenset({"TIMEIN", "PCMIN", "ANAIN"})
"""The channel types overplot decodes (docs/chapter10.md); the rest are listed, not read."""
NO_MEASUREMENTS = (
    "its setup record lists no measurements: give a channel map naming its words "
    "(docs/channel-maps.md)"
)


@dataclass(frozen=True)
class Ch10Channel:
    """One channel of a setup record: ID, type, whether overplot reads it (and why not)."""

    channel_id: int
    data_type: str  # R-x\CDT as written
    name: str  # R-x\DSI, the data source's name
    readable: bool
    why: str  # what it holds when readable, or the reason it is not
    packets: int

    @property
    def kind(self) -> str:
        return CHANNEL_TYPES.get(self.data_type, self.data_type or "unknown")

    def to_dict(self) -> dict[str, Any]:
        return {
            "id": self.channel_id, "data_type": self.data_type, "kind": self.kind,
            "name": self.name, "readable": self.readable, "note": self.why,
            "packets": self.packets,
        }  # fmt: skip


@dataclass(frozen=True)
class Ch10Listing:
    """A recording's channels, its measurement names, packets by data type, TMATS notes."""

    channels: tuple[Ch10Channel, ...]
    measurements: tuple[str, ...]
    packet_types: dict[str, int] = field(default_factory=dict)
    notes: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        return {
            "channels": [c.to_dict() for c in self.channels],
            "packet_types": dict(self.packet_types),
            "tmats_notes": list(self.notes),
        }


def ch10_listing(path: str | os.PathLike[str]) -> Ch10Listing:
    """The channels of a Chapter 10 recording's (first) setup record, and its packets.

    Raises
    ------
    DecodeError
        For a file with no setup record or a damaged packet (its byte offset named).
    """
    text: bytes | None = None
    per_channel: Counter[int] = Counter()
    per_type: Counter[str] = Counter()
    with open(path, "rb") as stream:
        for _offset, packet in read_packets(stream):
            per_channel[packet.header.channel_id] += 1
            per_type[type_name(packet.header.data_type)] += 1
            if text is None and packet.header.data_type == TYPE_SETUP:
                text = setup_text(packet)
    if text is None:
        raise DecodeError(f"{path}: no setup record (TMATS) packet", reason="malformed")
    record = read_tmats(text)
    a = record.attributes
    setup = setup_from_tmats(a)
    channels: list[Ch10Channel] = []
    for code, value in a.items():
        m = R_CHANNEL.match(code)
        if not m:
            continue
        r, n = m.groups()
        try:
            channel_id = int(value)
        except ValueError:
            continue
        data_type = a.get(f"R-{r}\\CDT-{n}", "")
        readable, why = _readability(a, setup, r, n, channel_id, data_type)
        channels.append(
            Ch10Channel(
                channel_id,
                data_type,
                a.get(f"R-{r}\\DSI-{n}", ""),
                readable,
                why,
                per_channel[channel_id],
            )
        )
    measurements = [
        layout_word.measurement.name
        for layout in setup.pcm.values()
        if not isinstance(layout, DecodeError)
        for layout_word in layout.words
    ] + [
        m.name
        for layout in setup.analog.values()
        if not isinstance(layout, DecodeError)
        for m in layout.measurements
    ]
    return Ch10Listing(tuple(channels), tuple(measurements), dict(per_type), record.notes)


def _readability(
    a: dict[str, str], setup: Setup, r: str, n: str, channel_id: int, data_type: str
) -> tuple[bool, str]:
    if a.get(f"R-{r}\\CHE-{n}") == "F":
        return False, "disabled in the setup record (R-x\\CHE F)"
    if data_type not in READ_TYPES:
        return False, f"{CHANNEL_TYPES.get(data_type, data_type)} channels are not read"
    if data_type == "TIMEIN":
        return True, "the time reference"
    if data_type == "PCMIN" and _no_measurements(a, a.get(f"R-{r}\\CDLN-{n}")):
        return False, NO_MEASUREMENTS
    layout = (setup.pcm if data_type == "PCMIN" else setup.analog).get(channel_id)
    if isinstance(layout, DecodeError):
        return False, str(layout).removeprefix(f"channel {channel_id}: ")
    if layout is None:
        return False, "not described"
    count = len(layout.words) if isinstance(layout, PcmLayout) else len(layout.measurements)
    return True, f"{count} measurement(s)"


def _no_measurements(a: dict[str, str], link: str | None) -> bool:
    """No D group shares the PCM channel's data link name, or it lists no measurement."""
    for code, value in a.items():
        m = re.match(r"^D-(\d+)\\DLN$", code)
        if m and value == link:
            return a.get(f"D-{m.group(1)}\\MN\\N-1", "0").strip() in ("", "0")
    return True


def file_parameters(path: str | os.PathLike[str]) -> list[str]:
    """Every parameter of a file by its own name, in its order (the time parameter included
    for the kinds that carry time as one: CSV, Parquet, MATLAB).

    Raises
    ------
    DecodeError
        For an unknown suffix or a file its kind's library cannot open.
    """
    path = Path(path)
    kind = file_kind(path).name
    try:
        if kind == "CSV":
            return csv_parameters(path)
        if kind == "Parquet":
            return list(pq.read_schema(path).names)
        if kind == "MATLAB":
            return [name for name, _shape, _type in scipy.io.whosmat(str(path))]
    except (OSError, ValueError, UnicodeDecodeError) as exc:
        raise DecodeError(f"{path}: cannot read its parameters: {exc}") from None
    return list(ch10_listing(path).measurements)
