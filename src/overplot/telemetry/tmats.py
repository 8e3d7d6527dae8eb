"""TMATS (IRIG 106 Chapter 9) setup records: read the attributes, write overplot's own.

A setup record is ASCII text of ``CODE:VALUE;`` statements (IRIG 106 Chapter 9). Reading keeps
every attribute by its code; what they mean for decoding is ``ch10_layout``'s business. The
writer describes one PCM channel of 32-bit IEEE floating-point words (one per channel of a
schema) and one time channel: the record ``Ch10Writer`` puts at the head of a recording.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from overplot.channels import Schema, validate_name

# IRIG 106 Chapter 4 Appendix C recommends this 32-bit minor frame synchronization pattern.
SYNC_PATTERN_32 = "11111110011010110010100001000000"
RCC_EDITION = "17"  # G\106: the edition of IRIG 106 the record follows


CHAPTER9_GROUPS = frozenset("GTRMPDBSACHV")
"""The attribute groups of IRIG 106 Chapter 9 (general, transmission, recorder, multiplex,
PCM format, PCM measurement, bus, message, PAM, conversion, hardware, vendor)."""
GROUPS_READ = frozenset("RPDC")
"""The groups whose attributes ``ch10_layout`` reads to decode a channel."""
_COMMENT = "COMMENT"  # Chapter 9's comment statement, allowed anywhere


@dataclass(frozen=True)
class TmatsRecord:
    """A setup record's attributes, ``{code: value}`` (codes as written, the first value of
    a code given twice), and ``notes``: one line per thing tolerated rather than refused."""

    attributes: dict[str, str]
    notes: tuple[str, ...] = ()


def _group(code: str) -> str:
    return code.split("\\", 1)[0].split("-", 1)[0]


def read_tmats(text: bytes | str) -> TmatsRecord:
    """The attributes of a setup record, and notes on what was tolerated in it.

    Real recorders write records that are not clean (a Heim GSS-100 gives M-1\\BB\\DLN
    twice), so nothing here refuses the record: a code given again keeps its first value, a
    statement that is not ``CODE:VALUE`` is skipped, codes outside Chapter 9's groups are
    kept (they are never read); each is noted. What the attributes mean is ``ch10_layout``'s
    business, and its refusals name a channel, not the whole file.
    """
    if isinstance(text, bytes):
        text = text.decode("latin-1")  # TMATS is ASCII; latin-1 keeps any stray byte
    attributes: dict[str, str] = {}
    repeats: dict[str, list[str]] = {}
    notes: list[str] = []
    unknown: list[str] = []
    for number, statement in enumerate(text.split(";"), start=1):
        statement = statement.strip()
        if not statement:
            continue
        code, sep, value = statement.partition(":")
        code, value = code.strip(), value.strip()
        if not sep or not code:
            shown = statement if len(statement) < 60 else statement[:57] + "..."
            notes.append(f"TMATS statement {number} ({shown!r}) is not CODE:VALUE: skipped")
            continue
        if code in attributes:
            repeats.setdefault(code, []).append(value)
            continue
        if code != _COMMENT and _group(code) not in CHAPTER9_GROUPS:
            unknown.append(code)
        attributes[code] = value
    for code, later in repeats.items():
        first = attributes[code]
        times = f"given {len(later) + 1} times"
        if _group(code) not in GROUPS_READ:
            notes.append(f"TMATS attribute {code} is {times} (overplot does not read it)")
            continue
        others = sorted({v for v in later if v != first})
        ignored = f"; {', '.join(map(repr, others))} ignored" if others else ", all the same"
        notes.append(
            f"TMATS attribute {code} is {times}: the first value {first!r} is used" + ignored
        )
    if unknown:
        notes.append(
            f"{len(unknown)} TMATS attribute(s) outside Chapter 9's groups, not read: "
            + ", ".join(unknown[:3])
            + (", ..." if len(unknown) > 3 else "")
        )
    return TmatsRecord(attributes, tuple(notes))


def parse_tmats(text: bytes | str) -> dict[str, str]:
    """The attributes of a setup record, ``{code: value}`` (``read_tmats`` without its notes)."""
    return read_tmats(text).attributes


def _statements(pairs: Iterable[tuple[str, object]]) -> str:
    return "".join(f"{code}:{value};\n" for code, value in pairs)


def write_pcm_setup(
    schema: Schema,
    *,
    time_channel_id: int,
    pcm_channel_id: int,
    frame_rate_hz: float,
    link_name: str = "OVERPLOT-PCM",
) -> str:
    """The setup record of a recording that ``Ch10Writer`` makes.

    One PCM Format 1 channel, unpacked, one minor frame per major frame (no subcommutation):
    the 32-bit sync pattern, then one 32-bit IEEE 754 single (C-d\\BFM FPT, C-d\\FPF
    IEEE_32) per channel of ``schema``, in schema order, each a measurement named as the
    channel, with no conversion (the values are in engineering units already).

    Parameters
    ----------
    schema
        The channels of the frames to be recorded.
    time_channel_id, pcm_channel_id
        The packet channel IDs of the time and the PCM data.
    frame_rate_hz
        Minor frames per second, Hz: with the frame length it gives the bit rate (P-d\\D2).
    """
    n = len(schema)
    bits_per_frame = 32 * (n + 1)
    pairs: list[tuple[str, object]] = [
        ("G\\PN", "overplot"),
        ("G\\106", RCC_EDITION),
        ("G\\DSI\\N", 1),
        ("G\\DSI-1", "OVERPLOT"),
        ("G\\DST-1", "STO"),
        ("R-1\\ID", "OVERPLOT"),
        ("R-1\\N", 2),
        ("R-1\\TK1-1", time_channel_id),
        ("R-1\\DSI-1", "TIME"),
        ("R-1\\CHE-1", "T"),
        ("R-1\\CDT-1", "TIMEIN"),
        ("R-1\\TTF-1", 1),
        ("R-1\\TK1-2", pcm_channel_id),
        ("R-1\\DSI-2", "PCM"),
        ("R-1\\CHE-2", "T"),
        ("R-1\\CDT-2", "PCMIN"),
        ("R-1\\CDLN-2", link_name),
        ("R-1\\PDTF-2", 1),
        ("R-1\\PDP-2", "UN"),
        ("P-1\\DLN", link_name),
        ("P-1\\D1", "NRZ-L"),
        ("P-1\\D2", round(bits_per_frame * frame_rate_hz)),
        ("P-1\\D3", "U"),
        ("P-1\\D4", "N"),
        ("P-1\\TF", "ONE"),
        ("P-1\\F1", 32),
        ("P-1\\F2", "M"),
        ("P-1\\F3", "NO"),
        ("P-1\\MF\\N", 1),
        ("P-1\\MF1", n + 1),
        ("P-1\\MF2", bits_per_frame),
        ("P-1\\MF3", "FPT"),
        ("P-1\\MF4", 32),
        ("P-1\\MF5", SYNC_PATTERN_32),
        ("D-1\\DLN", link_name),
        ("D-1\\ML\\N", 1),
        ("D-1\\MLN-1", "OVERPLOT"),
        ("D-1\\MN\\N-1", n),
    ]
    for k, name in enumerate(schema.names, start=1):
        loc = f"1-{k}-1-1"
        pairs += [
            (f"D-1\\MN-1-{k}", name),
            (f"D-1\\LT-1-{k}", "WDFR"),
            (f"D-1\\MML\\N-1-{k}", 1),
            (f"D-1\\MNF\\N-1-{k}-1", 1),
            (f"D-1\\WP-{loc}", k),
            (f"D-1\\WI-{loc}", 0),
            (f"D-1\\FP-{loc}", 1),
            (f"D-1\\FI-{loc}", 1),
            (f"D-1\\WFM-{loc}", "FW"),
        ]
    for k, name in enumerate(schema.names, start=1):
        unit = validate_name(name)
        pairs += [
            (f"C-{k}\\DCN", name),
            (f"C-{k}\\MN3", unit.suffix if unit else "none"),  # ASCII, as TMATS is
            (f"C-{k}\\BFM", "FPT"),
            (f"C-{k}\\FPF", "IEEE_32"),
            (f"C-{k}\\DCT", "NON"),
        ]
    return _statements(pairs)
