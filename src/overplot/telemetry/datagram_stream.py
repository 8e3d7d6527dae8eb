"""The stateful decoder of a stream of overplot datagrams: schemas, order, time, bad values.

One ``DatagramStream`` serves a socket. It remembers the schemas announced (by id, so data
from any sender that announced the same schema matches) and, per sender, the last sequence
number and source time. Each datagram either becomes a frame or is counted under one reason
and dropped; ``feed`` never raises. The rules are those of docs/datagram.md, "Bad input".
"""

from __future__ import annotations

from collections import Counter, OrderedDict
from collections.abc import Hashable
from dataclasses import dataclass

import numpy as np

from overplot.channels import Schema
from overplot.errors import DecodeError
from overplot.telemetry.continuity import SeqStep, sequence_step
from overplot.telemetry.datagram import (
    MAX_DATAGRAM_BYTES,
    SEQ_MODULUS,
    DataDatagram,
    decode_datagram,
)
from overplot.telemetry.frame import Frame


@dataclass
class _Sender:
    schema_id: int | None = None
    last_seq: int | None = None
    last_t_s: float = float("-inf")
    rejected_in_row: int = 0


class DatagramStream:
    """Decode datagrams into frames, counting every rejection by reason.

    Parameters
    ----------
    max_bytes
        Longer datagrams are counted ``oversized`` and dropped.
    reorder_window
        A sequence number this many or fewer behind the last accepted one is a late datagram
        (``out_of_order``, dropped); up to this many ahead, the numbers skipped are counted
        ``missing``; further either way, the sender's numbering started again (``restarts``,
        once: a jump is not millions of lost datagrams) and its stream goes on from there.
    resync_after
        After this many datagrams in a row from one sender are dropped as duplicate, out of
        order or going back in time, the stream accepts the sender's new numbering and time
        (``resyncs``) rather than drop it for ever.
    max_schemas, max_senders
        Bounds on what is remembered, so that a flood of announcements or of source
        addresses cannot grow memory; the least recently used is forgotten first. A schema
        that data has been decoded with (the live one) is forgotten only for an announcement
        from a sender whose data is decoded, or when every schema remembered is in use: a
        flood of announcements from other sockets cannot stop the live stream.
    """

    def __init__(
        self,
        *,
        max_bytes: int = MAX_DATAGRAM_BYTES,
        reorder_window: int = 1024,
        resync_after: int = 40,
        max_schemas: int = 64,
        max_senders: int = 64,
    ) -> None:
        self.counters: Counter[str] = Counter()
        self._max_bytes = max_bytes
        self._window = reorder_window
        self._resync_after = resync_after
        self._max_schemas = max_schemas
        self._max_senders = max_senders
        self._schemas: OrderedDict[int, Schema] = OrderedDict()
        self._in_use: OrderedDict[int, None] = OrderedDict()  # ids data was decoded with
        self._senders: OrderedDict[Hashable, _Sender] = OrderedDict()

    def schema(self, sid: int) -> Schema | None:
        """The schema announced under id ``sid``, if it is remembered."""
        return self._schemas.get(sid)

    def _sender(self, addr: Hashable) -> _Sender:
        state = self._senders.get(addr)
        if state is None:
            state = self._senders[addr] = _Sender()
            if len(self._senders) > self._max_senders:
                self._senders.popitem(last=False)
                self.counters["senders_forgotten"] += 1
        else:
            self._senders.move_to_end(addr)
        return state

    def feed(self, buf: bytes, addr: Hashable = None) -> list[Frame]:
        """Decode one datagram from ``addr``: its frame, or no frame when it was an
        announcement or was dropped (the reason is counted in ``counters``)."""
        self.counters["datagrams"] += 1
        try:
            decoded = decode_datagram(buf, max_bytes=self._max_bytes)
        except DecodeError as exc:
            self.counters[exc.reason] += 1
            return []
        state = self._sender(addr)
        if isinstance(decoded, DataDatagram):
            frame = self._data(decoded, state)
            return [] if frame is None else [frame]
        sid = decoded.schema_id
        self._schemas[sid] = decoded.schema
        self._schemas.move_to_end(sid)
        if len(self._schemas) > self._max_schemas:
            self._forget_a_schema(live_sender=state.last_seq is not None)
        self.counters["announcements"] += 1
        if state.schema_id is not None and state.schema_id != sid:
            self.counters["schema_changes"] += 1
        state.schema_id = sid
        return []

    def _forget_a_schema(self, *, live_sender: bool) -> None:
        """The least recently announced schema; for a sender that has sent no data yet, the
        least recently announced that no data was decoded with (its own new one when every
        other is in use)."""
        unused = next((sid for sid in self._schemas if sid not in self._in_use), None)
        if live_sender or unused is None:
            self._schemas.popitem(last=False)
        else:
            del self._schemas[unused]
        self.counters["schemas_forgotten"] += 1

    def _used(self, sid: int) -> None:
        self._in_use[sid] = None
        self._in_use.move_to_end(sid)
        if len(self._in_use) > self._max_schemas:
            self._in_use.popitem(last=False)

    def _reject(self, state: _Sender, reason: str) -> bool:
        """Count a rejection; True when the sender has earned a resync instead."""
        state.rejected_in_row += 1
        if state.rejected_in_row >= self._resync_after:
            self.counters["resyncs"] += 1
            return True
        self.counters[reason] += 1
        return False

    def _data(self, d: DataDatagram, state: _Sender) -> Frame | None:
        schema = self._schemas.get(d.schema_id)
        if schema is None:
            self.counters["unknown_schema"] += 1
            return None
        if len(schema) != d.values.shape[0]:
            self.counters["bad_schema"] += 1
            return None
        if not np.isfinite(d.t_s):
            self.counters["bad_time"] += 1
            return None
        if state.last_seq is not None:
            kind, missing = sequence_step(
                d.seq, state.last_seq, modulus=SEQ_MODULUS, window=self._window
            )
            reason = None
            if kind is SeqStep.DUPLICATE:
                reason = "duplicate"
            elif kind is SeqStep.LATE:
                reason = "out_of_order"
            elif kind is SeqStep.JUMP:
                self.counters["restarts"] += 1
            elif d.t_s <= state.last_t_s:
                reason = "time_not_increasing"
            else:
                self.counters["missing"] += missing
            if reason is not None and not self._reject(state, reason):
                return None
        state.last_seq, state.last_t_s, state.rejected_in_row = d.seq, d.t_s, 0
        values = d.values
        finite = np.isfinite(values)
        if not finite.all():
            nan = np.isnan(values)
            self.counters["nan_values"] += int(nan.sum())
            self.counters["inf_values"] += int((~finite & ~nan).sum())
            values[~finite] = np.nan  # infinity is never a measurement: mark it missing
        self.counters["frames"] += 1
        self._used(d.schema_id)
        return Frame(d.t_s, schema, values, d.seq)
