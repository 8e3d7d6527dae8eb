"""What a setup record says about each channel: where each measurement is and how it converts.

From the TMATS attributes (IRIG 106-17 Chapter 9) this builds, for each recorded channel:

* PCM (R-x\\CDT PCMIN): the minor frame linked by R-x\\CDLN to its P group (word lengths,
  sync pattern), the measurements of the D group that shares the data link name (word
  positions), and each measurement's C group (binary format, conversion);
* analog (ANAIN): the subchannels' measurements (R-x\\AMN), sample rate, C groups;
* time (TIMEIN): the channel IDs.

The supported subset is that of docs/chapter10.md. Whatever lies outside it is not guessed:
the channel's layout becomes the message that names what was met, raised as ``DecodeError``
(reason ``unsupported``) when a packet of that channel is decoded.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from overplot.errors import DecodeError

R_CHANNEL = re.compile(r"^R-(\d+)\\TK1-(\d+)$")
"""A recorder channel's ID attribute, R-x\\TK1-n: (x, n)."""
_MFW_POSITION = re.compile(r"^P-(\d+)\\MFW1-(\d+)$")
MAX_WORDS = 8192  # words per minor frame accepted: a damaged record cannot ask for gigabytes


def _unsupported(message: str) -> DecodeError:
    return DecodeError(message, reason="unsupported")


@dataclass(frozen=True)
class Measurement:
    """One measurement: its binary format and conversion to engineering units.

    ``binary_format`` is ``UNS`` (unsigned), ``TWO`` (two's complement) or ``FPT`` (IEEE 754
    single); the engineering-unit value is ``sum(coefficients[i] * raw**i)`` (C-d\\DCT COE;
    NON is ``(0.0, 1.0)``).
    """

    name: str
    binary_format: str
    coefficients: tuple[float, ...]
    units: str  # C-d\MN3 as written, for information


@dataclass(frozen=True)
class PcmWord:
    """Where a measurement lies in a minor frame: its first 16-bit unit and its length."""

    measurement: Measurement
    unit_offset: int  # 16-bit units from the start of the minor frame (the sync is at 0)
    bits: int  # 16 or 32


@dataclass(frozen=True)
class PcmLayout:
    """A fixed-format minor frame in unpacked mode with 16-bit alignment."""

    channel_id: int
    frame_units: int  # 16-bit units of one minor frame, sync included
    sync_units: tuple[int, ...]  # the sync pattern as 16-bit units, most significant first
    words: tuple[PcmWord, ...]
    frame_period_s: float | None  # bits per minor frame / bit rate, when the rate is given


@dataclass(frozen=True)
class AnalogLayout:
    """An analog channel: its subchannels' measurements in order, and the sample rate."""

    channel_id: int
    measurements: tuple[Measurement, ...]
    sample_rate_hz: float | None


@dataclass(frozen=True)
class Setup:
    """A setup record's channels: a layout, or the reason overplot refuses the channel."""

    pcm: dict[int, PcmLayout | DecodeError]
    analog: dict[int, AnalogLayout | DecodeError]
    time_channels: frozenset[int]

    def described(self, channel_id: int) -> bool:
        return channel_id in self.pcm or channel_id in self.analog


class _Attributes:
    """Lookups in a setup record that name the attribute when it is missing or malformed."""

    def __init__(self, attributes: dict[str, str]) -> None:
        self.a = attributes
        self._groups: dict[tuple[str, str], dict[str, list[str]]] = {}

    def get(self, code: str) -> str | None:
        return self.a.get(code)

    def need(self, code: str, what: str) -> str:
        value = self.a.get(code)
        if value is None or value == "":
            raise _unsupported(f"TMATS gives no {code} ({what})")
        return value

    def integer(self, code: str, what: str, default: int | None = None) -> int:
        value = self.a.get(code)
        if value is None and default is not None:
            return default
        text = self.need(code, what)
        try:
            return int(text)
        except ValueError:
            raise _unsupported(f"TMATS {code} ({what}) is {text!r}, not an integer") from None

    def number(self, code: str, what: str) -> float:
        text = self.need(code, what)
        try:
            return float(text)
        except ValueError:
            raise _unsupported(f"TMATS {code} ({what}) is {text!r}, not a number") from None

    def rate(self, code: str, what: str) -> float:
        """A positive, finite rate (Hz or bit/s)."""
        value = self.number(code, what)
        if not 0 < value < math.inf:
            raise _unsupported(f"TMATS {code} ({what}) is {value!r}, not a positive rate")
        return value

    def group_with(self, group: str, field: str, value: str) -> str:
        """The index ``d`` of the one ``<group>-d\\<field>`` whose value is ``value``."""
        index = self._groups.get((group, field))
        if index is None:  # one pass over the record per (group, field), not per lookup
            pattern = re.compile(rf"^{group}-(\d+)\\{re.escape(field)}$")
            index = self._groups[(group, field)] = {}
            for code, v in self.a.items():
                if m := pattern.match(code):
                    index.setdefault(v, []).append(m.group(1))
        found = index.get(value, [])
        if len(found) != 1:
            how = "no" if not found else f"{len(found)}"
            raise _unsupported(f"TMATS has {how} {group} group with {group}-d\\{field} {value!r}")
        return found[0]


def _measurement(at: _Attributes, name: str) -> Measurement:
    c = at.group_with("C", "DCN", name)
    p = f"C-{c}\\"
    fmt = at.need(p + "BFM", f"binary format of {name}")
    if fmt not in ("UNS", "TWO", "FPT"):
        raise _unsupported(
            f"measurement {name}: binary format {p}BFM {fmt!r} is not supported "
            "(UNS, TWO or FPT with FPF IEEE_32)"
        )
    if (
        fmt == "FPT"
        and (fpf := at.need(p + "FPF", f"floating-point format of {name}")) != "IEEE_32"
    ):
        raise _unsupported(
            f"measurement {name}: floating-point format {p}FPF {fpf!r} (IEEE_32 only)"
        )
    kind = at.need(p + "DCT", f"conversion type of {name}")
    if kind == "NON":
        coefficients: tuple[float, ...] = (0.0, 1.0)
    elif kind == "COE":
        order = at.integer(p + "CO\\N", f"polynomial order of {name}")
        if not 0 <= order <= 16:
            raise _unsupported(f"measurement {name}: polynomial order {p}CO\\N {order} (0 to 16)")
        coefficients = tuple(
            at.number(f"{p}CO-{i}" if i else f"{p}CO", f"coefficient {i} of {name}")
            for i in range(order + 1)
        )
    else:
        raise _unsupported(
            f"measurement {name}: conversion {p}DCT {kind!r} is not supported (NON or COE)"
        )
    return Measurement(name, fmt, coefficients, at.get(p + "MN3") or "")


def _sync_units(at: _Attributes, p: str) -> tuple[int, ...]:
    bits = at.integer(p + "MF4", "sync pattern length")
    pattern = at.need(p + "MF5", "sync pattern")
    if bits <= 0 or bits % 16 or len(pattern) != bits or set(pattern) - {"0", "1"}:
        raise _unsupported(
            f"sync pattern {p}MF5 {pattern!r} of {p}MF4 {bits} bits: only patterns of 0 and 1 "
            "whose length is a multiple of 16 bits are supported in unpacked mode"
        )
    return tuple(int(pattern[i : i + 16], 2) for i in range(0, bits, 16))


def _word_bits(at: _Attributes, d: str, words: int) -> list[int]:
    p = f"P-{d}\\"
    common = at.integer(p + "F1", "common word length")
    bits = [common] * (words + 1)  # bits[w] for word position w = 1 .. words
    for code in at.a:
        m = _MFW_POSITION.match(code)
        if m and m.group(1) == d:
            position = at.integer(code, "word position with its own length")
            if not 1 <= position <= words:
                raise _unsupported(f"{code} names word {position} of a {words}-word minor frame")
            bits[position] = at.integer(f"{p}MFW2-{m.group(2)}", f"length of word {position}")
    odd = sorted({b for b in bits[1:] if b not in (16, 32)})
    if odd:
        raise _unsupported(
            f"P-{d}: words of {odd} bits; unpacked mode is supported for 16- and 32-bit words "
            "only (other lengths are padded in ways the reader does not guess)"
        )
    return bits


def _pcm(at: _Attributes, r: str, n: str, channel_id: int) -> PcmLayout:
    rp = f"R-{r}\\"
    if (fmt := at.get(f"{rp}PDTF-{n}")) not in (None, "1"):
        raise _unsupported(f"channel {channel_id}: PCM data type format {rp}PDTF-{n} {fmt!r}")
    if (packing := at.get(f"{rp}PDP-{n}")) not in (None, "UN"):
        raise _unsupported(
            f"channel {channel_id}: PCM packing {rp}PDP-{n} {packing!r} (UN, unpacked, only)"
        )
    link = at.need(f"{rp}CDLN-{n}", f"data link name of channel {channel_id}")
    d = at.group_with("P", "DLN", link)
    p = f"P-{d}\\"
    for code, allowed in (("TF", ("ONE",)), ("F2", ("M",)), ("F3", ("NO",)), ("MF3", ("FPT",))):
        value = at.get(p + code)
        if value is not None and value not in allowed:
            raise _unsupported(f"PCM format {p}{code} {value!r} is not supported ({allowed[0]})")
    minor_frames = at.integer(p + "MF\\N", "minor frames per major frame")
    subframes = at.integer(p + "ISF\\N", "subframe ID counters", default=0)
    if minor_frames != 1 or subframes:
        raise _unsupported(
            f"PCM format P-{d} has {minor_frames} minor frames per major frame and {subframes} "
            "subframe ID counters: subcommutated frames are not supported"
        )
    words = at.integer(p + "MF1", "words per minor frame, sync included") - 1
    if not 1 <= words < MAX_WORDS:
        raise _unsupported(f"{p}MF1 gives {words + 1} words per minor frame (2 to {MAX_WORDS})")
    sync = _sync_units(at, p)
    bits = _word_bits(at, d, words)
    frame_bits = at.integer(p + "MF2", "bits per minor frame")
    if frame_bits != 16 * len(sync) + sum(bits[1:]):
        raise _unsupported(
            f"PCM format P-{d}: {p}MF2 says {frame_bits} bits per minor frame, but the sync "
            f"and words add up to {16 * len(sync) + sum(bits[1:])}"
        )
    offsets = [0, len(sync)]
    for w in range(1, words):
        offsets.append(offsets[-1] + bits[w] // 16)
    x = at.group_with("D", "DLN", link)
    placed = [_placed(at, x, k, name, words) for k, name in _measurement_names(at, x)]
    period = frame_bits / at.rate(p + "D2", "bit rate") if at.get(p + "D2") else None
    return PcmLayout(
        channel_id,
        offsets[-1] + bits[words] // 16 if words else len(sync),
        sync,
        tuple(PcmWord(_measurement(at, name), offsets[wp], bits[wp]) for name, wp in placed),
        period,
    )


def _measurement_names(at: _Attributes, x: str) -> list[tuple[int, str]]:
    lists = at.integer(f"D-{x}\\ML\\N", "number of measurement lists")
    if lists != 1:
        raise _unsupported(f"D-{x} has {lists} measurement lists: format changes are not supported")
    count = at.integer(f"D-{x}\\MN\\N-1", "number of measurements")
    names = [
        (k, at.need(f"D-{x}\\MN-1-{k}", f"name of measurement {k}")) for k in range(1, count + 1)
    ]
    if len({name for _, name in names}) != len(names):
        raise _unsupported(f"D-{x} names a measurement twice")
    return names


def _placed(at: _Attributes, x: str, k: int, name: str, words: int) -> tuple[str, int]:
    p, loc = f"D-{x}\\", f"1-{k}-1-1"
    location = at.get(f"{p}LT-1-{k}")
    locations = at.integer(f"{p}MML\\N-1-{k}", "number of locations", default=1)
    fragments = at.integer(f"{p}MNF\\N-1-{k}-1", "number of fragments", default=1)
    if location != "WDFR" or locations != 1 or fragments != 1:
        raise _unsupported(
            f"measurement {name}: location type {location!r} with {locations} locations and "
            f"{fragments} fragments; one whole word located by word and frame (WDFR) only"
        )
    for code, allowed in (("WI", ("0",)), ("FP", ("1",)), ("FI", ("0", "1")), ("WFM", ("FW",))):
        value = at.get(f"{p}{code}-{loc}")
        if value is not None and value not in allowed:
            raise _unsupported(
                f"measurement {name}: {p}{code}-{loc} {value!r} (supercommutated, "
                "subcommutated or part-word measurements are not supported)"
            )
    position = at.integer(f"{p}WP-{loc}", f"word position of {name}")
    if not 1 <= position <= words:
        raise _unsupported(f"measurement {name} is at word {position} of a {words}-word frame")
    return name, position


def _analog(at: _Attributes, r: str, n: str, channel_id: int) -> AnalogLayout:
    rp = f"R-{r}\\"
    if (fmt := at.get(f"{rp}ATF-{n}")) not in (None, "1"):
        raise _unsupported(f"channel {channel_id}: analog data type format {rp}ATF-{n} {fmt!r}")
    count = at.integer(f"{rp}ACH\\N-{n}", f"analog subchannels of channel {channel_id}")
    if not 1 <= count <= 255:
        raise _unsupported(f"channel {channel_id}: {rp}ACH\\N-{n} {count} subchannels (1 to 255)")
    names = [at.need(f"{rp}AMN-{n}-{m}", f"subchannel {m} name") for m in range(1, count + 1)]
    for m in range(1, count + 1):
        if (bits := at.get(f"{rp}ADL-{n}-{m}")) not in (None, "16"):
            raise _unsupported(f"channel {channel_id} subchannel {m}: {bits}-bit samples (16 only)")
    measurements = tuple(_measurement(at, name) for name in names)
    if any(m.binary_format == "FPT" for m in measurements):
        raise _unsupported(f"channel {channel_id}: analog samples are integers, not FPT")
    rate = at.get(f"{rp}ASR-{n}")
    return AnalogLayout(
        channel_id, measurements, at.number(f"{rp}ASR-{n}", "sample rate") if rate else None
    )


def setup_from_tmats(attributes: dict[str, str]) -> Setup:
    """Each enabled channel's layout (or the reason it is refused) from a setup record."""
    at = _Attributes(attributes)
    pcm: dict[int, PcmLayout | DecodeError] = {}
    analog: dict[int, AnalogLayout | DecodeError] = {}
    times: set[int] = set()
    for code in attributes:
        m = R_CHANNEL.match(code)
        if not m:
            continue
        r, n = m.groups()
        try:
            channel_id = at.integer(code, "channel ID")
        except DecodeError:
            continue  # a channel that cannot be named cannot be asked for
        if at.get(f"R-{r}\\CHE-{n}") == "F":
            continue
        kind = at.get(f"R-{r}\\CDT-{n}")
        if kind == "TIMEIN":
            times.add(channel_id)
            continue
        # Channels of other kinds are left out: their packets are refused by data type.
        try:
            if kind == "PCMIN":
                pcm[channel_id] = _pcm(at, r, n, channel_id)
            elif kind == "ANAIN":
                analog[channel_id] = _analog(at, r, n, channel_id)
        except DecodeError as exc:
            refused = DecodeError(f"channel {channel_id}: {exc}", reason=exc.reason)
            (pcm if kind == "PCMIN" else analog)[channel_id] = refused
    return Setup(pcm, analog, frozenset(times))
