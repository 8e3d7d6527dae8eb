"""Telemetry in: frames, decoders and sources (overplot datagram, Chapter 10, CSV/Parquet).

``frame``: the Frame. ``datagram``, ``datagram_stream``, ``datagram_sender``: the overplot
UDP datagram (docs/datagram.md). ``receiver``: the asyncio UDP receiver. ``ch10_*`` and
``tmats``: IRIG 106 Chapter 10 files, Chapter 10 over UDP and the writer
(docs/chapter10.md). ``tables``, ``mat``: CSV/Parquet and MATLAB files. ``sources``: the one
registry from a file's suffix to its reader and writer (``open_frames``). ``replay``: paced
replay on an injectable clock. ``channel_map``: parameter names to channels, and the time
parameter (docs/channel-maps.md).
"""
