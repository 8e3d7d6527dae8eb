"""Chapter 10 packets to frames: the setup record, the time reference, PCM and analog data.

One decoder serves one recording or one live stream (files and UDP share it). It keeps the
current setup record (TMATS) and the latest time packet; each PCM or analog packet becomes
frames stamped with source time:

    t_s = (day - first day) * 86,400 s + time of day of the last time packet
          + (the sample's relative time counter - that packet's counter) * 100 ns

so ``t_s`` is the IRIG time of day, s, on the day of the first time packet (exact in 100 ns
ticks; ``ticks / 1e7`` is the one rounding). Frames of one channel must continue its stream
(``continuity``: later in time, or the start of a new stream); those that do not (a duplicate,
a step back) are dropped and counted ``time_not_increasing`` (``intake``: the reasons every
file kind counts).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from overplot.errors import DecodeError
from overplot.telemetry.ch10_bodies import (
    TICKS_PER_DAY,
    PcmPlan,
    TimeStamp,
    analog_samples,
    setup_text,
    time_stamp,
)
from overplot.telemetry.ch10_layout import AnalogLayout, PcmLayout, Setup, setup_from_tmats
from overplot.telemetry.ch10_packet import (
    RTC_HZ,
    RTC_MODULUS,
    TYPE_ANALOG1,
    TYPE_EVENT,
    TYPE_INDEX,
    TYPE_PCM1,
    TYPE_SETUP,
    TYPE_TIME1,
    Packet,
    type_name,
)
from overplot.telemetry.channel_map import Binding, ChannelMap, direct_binding
from overplot.telemetry.continuity import Continuity
from overplot.telemetry.frame import Frame
from overplot.telemetry.intake import TIME_NOT_INCREASING
from overplot.telemetry.tmats import read_tmats

# Packets that carry no parameters and are skipped without a word: recording events and
# the file index (Computer-Generated Data Formats 2 and 3).
_SKIPPED = {TYPE_EVENT: "events_skipped", TYPE_INDEX: "index_skipped"}


@dataclass
class _Channel:
    plan: PcmPlan | AnalogLayout
    binding: Binding
    continuity: Continuity = field(default_factory=Continuity)
    frames: int = 0


class Ch10Decoder:
    """Decode Chapter 10 packets into frames.

    Parameters
    ----------
    channel_map
        Maps the setup record's measurement names to channels; without one, every
        measurement must be named as a channel already (``Ch10Writer`` does so).
    setup
        TMATS text to use until (or instead of) a setup record packet arrives, e.g. for a
        live stream that does not repeat its setup record.
    skip_unsupported
        Count and skip packets of data types outside the supported subset instead of
        refusing them.
    """

    def __init__(
        self,
        *,
        channel_map: ChannelMap | None = None,
        setup: bytes | str | None = None,
        skip_unsupported: bool = False,
    ) -> None:
        self.counters: Counter[str] = Counter()
        self.tmats_notes: list[str] = []
        """What the setup records held that was tolerated, not refused (``tmats.read_tmats``):
        one line each, counted ``tmats_notes``."""
        self._map = channel_map
        self._skip = skip_unsupported
        self._setup: Setup | None = None
        self._setup_text: bytes | None = None
        self._channels: dict[tuple[int, int], _Channel] = {}  # by (channel ID, data type)
        self._time: TimeStamp | None = None
        self._first_day: int | None = None
        self._day_format: bool | None = None
        self._year_days = 0  # days of the years passed in day-of-year format
        if setup is not None:
            self.use_setup(setup.encode("latin-1") if isinstance(setup, str) else setup)

    def use_setup(self, text: bytes) -> None:
        """Make ``text`` (TMATS) the setup record that governs the packets that follow."""
        if text == self._setup_text:
            return  # the same record repeated (a live stream sends it every second)
        record = read_tmats(text)
        self._setup = setup_from_tmats(record.attributes)
        if record.notes:
            self.tmats_notes += record.notes
            self.counters["tmats_notes"] += len(record.notes)
        if self._setup_text is not None:
            self.counters["setup_changes"] += 1
        self._setup_text = text
        self._channels = {}

    def decode(self, packet: Packet) -> list[Frame]:
        """The frames of one packet (none for setup, time and skipped packets).

        Raises
        ------
        DecodeError
            For a malformed packet, or one outside the supported subset (reason
            ``unsupported``, the message naming what it met), or data before a setup
            record (``no_setup``) or before a time packet (``no_time``).
        """
        dtype = packet.header.data_type
        if dtype == TYPE_SETUP:
            self.use_setup(setup_text(packet))
            return []
        if dtype == TYPE_TIME1:
            self._use_time(time_stamp(packet))
            return []
        if dtype in _SKIPPED:
            self.counters[_SKIPPED[dtype]] += 1
            return []
        if dtype not in (TYPE_PCM1, TYPE_ANALOG1):
            message = (
                f"packet data type {type_name(dtype)} on channel {packet.header.channel_id} "
                "is not supported (setup record 0x01, time 0x11, PCM 0x09, analog 0x21)"
            )
            if self._skip:
                self.counters["unsupported_skipped"] += 1
                return []
            raise DecodeError(message, reason="unsupported")
        channel = self._channel(packet)
        if channel is None:
            return []
        if self._time is None:
            raise DecodeError(
                f"data on channel {packet.header.channel_id} before any time packet",
                reason="no_time",
            )
        if isinstance(channel.plan, PcmPlan):
            return self._pcm(packet, channel, channel.plan)
        return self._analog(packet, channel, channel.plan)

    def _use_time(self, stamp: TimeStamp) -> None:
        if self._day_format is not None and stamp.day_format != self._day_format:
            raise DecodeError(
                "time packets switch between day-of-year and month-and-year formats",
                reason="bad_time",
            )
        if self._first_day is None:
            self._first_day, self._day_format = stamp.day, stamp.day_format
        previous = self._time
        if stamp.day_format and previous is not None and stamp.day < previous.day - 300:
            # Day-of-year format names no year: 1 after 365 (or 366) is a new year's day.
            self._year_days += 366 if previous.leap else 365
        self._time = stamp
        self.counters["time_packets"] += 1

    def _channel(self, packet: Packet) -> _Channel | None:
        cid, dtype = packet.header.channel_id, packet.header.data_type
        known = self._channels.get((cid, dtype))
        if known is not None:
            return known
        if self._setup is None:
            raise DecodeError(f"data on channel {cid} before any setup record", reason="no_setup")
        found = (
            self._setup.pcm if packet.header.data_type == TYPE_PCM1 else self._setup.analog
        ).get(cid)
        if found is None:
            message = (
                f"the setup record does not describe channel {cid} as "
                f"{'PCMIN' if packet.header.data_type == TYPE_PCM1 else 'ANAIN'} "
                f"(it carries {type_name(packet.header.data_type)} packets)"
            )
            if self._skip:
                self.counters["undescribed_skipped"] += 1
                return None
            raise DecodeError(message, reason="unsupported")
        if isinstance(found, DecodeError):
            if self._skip:
                self.counters["unsupported_skipped"] += 1
                return None
            # A new exception each time: raising one object again and again grows its traceback.
            raise DecodeError(str(found), reason=found.reason)
        names, plan = self._plan(found)
        what = f"channel {cid} of the setup record"
        binding = (
            self._map.bind(names, what=what) if self._map else direct_binding(names, what=what)
        )
        channel = self._channels[(cid, dtype)] = _Channel(plan, binding)
        return channel

    @staticmethod
    def _plan(layout: PcmLayout | AnalogLayout) -> tuple[tuple[str, ...], PcmPlan | AnalogLayout]:
        if isinstance(layout, PcmLayout):
            plan = PcmPlan(layout)
            return plan.names, plan
        return tuple(m.name for m in layout.measurements), layout

    def _ticks(self, rtc: NDArray[np.int64]) -> NDArray[np.int64]:
        """Ticks (100 ns) since midnight of the first day, for relative-time-counter values."""
        assert self._time is not None and self._first_day is not None
        day = self._time.day + self._year_days - self._first_day
        base = day * TICKS_PER_DAY + self._time.ticks_of_day
        delta = (rtc - self._time.rtc) % RTC_MODULUS
        delta = np.where(delta >= RTC_MODULUS // 2, delta - RTC_MODULUS, delta)
        return base + delta

    def _frames(
        self, channel: _Channel, ticks: NDArray[np.int64], values: NDArray[np.float64]
    ) -> list[Frame]:
        # A frame must continue its channel's stream (later than the last, or the start of a
        # new stream: a restarted sender, the next recording of a file), as the engine judges
        # it. In plain Python: a packet holds a few frames, and numpy's overhead would dominate.
        stamps: list[int] = ticks.tolist()
        judge = channel.continuity.judge
        keep = [i for i, tick in enumerate(stamps) if judge(tick / RTC_HZ).taken]
        if len(keep) < len(stamps):
            self.counters[TIME_NOT_INCREASING] += len(stamps) - len(keep)
            if not keep:
                return []
            stamps, values = [stamps[i] for i in keep], values[keep]
        if channel.binding.gain is None:
            values = channel.binding.apply(values)
        else:
            with np.errstate(over="ignore", invalid="ignore"):
                values = channel.binding.apply(values)
        finite = np.isfinite(values)
        if not finite.all():  # the rule of the datagram: NaN is missing, infinity made missing
            nan = np.isnan(values)
            self.counters["nan_values"] += int(nan.sum())
            self.counters["inf_values"] += int((~finite & ~nan).sum())
            values[~finite] = np.nan
        schema, first = channel.binding.schema, channel.frames
        channel.frames += len(stamps)
        self.counters["frames"] += len(stamps)
        # ticks / 10**7 on Python ints is the one, correctly rounded, division.
        return [Frame(t / RTC_HZ, schema, values[i], first + i) for i, t in enumerate(stamps)]

    def _pcm(self, packet: Packet, channel: _Channel, plan: PcmPlan) -> list[Frame]:
        ipts, units = plan.frames(packet)
        if ipts is None:
            if units.shape[0] > 1 and plan.layout.frame_period_s is None:
                raise DecodeError(
                    f"PCM packet on channel {packet.header.channel_id} holds {units.shape[0]} "
                    "minor frames without intra-packet time stamps, and the setup record "
                    "gives no bit rate (P-d\\D2) to time them",
                    reason="unsupported",
                )
            period = plan.layout.frame_period_s or 0.0
            steps = np.round(np.arange(units.shape[0]) * period * RTC_HZ).astype(np.int64)
            ipts = packet.header.rtc + steps
        ticks = self._ticks(ipts & (RTC_MODULUS - 1))
        synced = plan.in_sync(units)
        if not synced.all():
            self.counters["pcm_sync_errors"] += int(synced.size - synced.sum())
            ticks, units = ticks[synced], units[synced]
        if units.shape[0] == 0:
            return []
        return self._frames(channel, ticks, plan.values(units))

    def _analog(self, packet: Packet, channel: _Channel, layout: AnalogLayout) -> list[Frame]:
        values = analog_samples(packet, layout)
        count = values.shape[0]
        if count > 1 and layout.sample_rate_hz is None:
            raise DecodeError(
                f"analog packet on channel {packet.header.channel_id} holds {count} samples "
                "per subchannel and the setup record gives no sample rate (R-x\\ASR-n)",
                reason="unsupported",
            )
        rate = layout.sample_rate_hz or 1.0
        steps = np.round(np.arange(count) * (RTC_HZ / rate)).astype(np.int64)
        ticks = self._ticks(packet.header.rtc + steps)
        return self._frames(channel, ticks, values)
