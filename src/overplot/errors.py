"""The domain errors of overplot.

Each subclasses the builtin a caller would catch anyway, so that ``except ValueError`` still
works, while a caller that cares can tell a bad model card from a bad datagram. All of them
are also ``OverplotError``: what the command line reports as one line instead of a traceback.
"""


class OverplotError(Exception):
    """Something a user can cause and fix: its message is the one line they need."""


class ModelError(OverplotError, ValueError):
    """A state-space model is malformed: wrong matrix shapes, non-finite entries, bad names."""


class AssemblyError(OverplotError, ValueError):
    """Named blocks cannot be joined: an algebraic loop, a dangling or unused signal,
    or mixed sample times. The message names the signals involved."""


class CardError(OverplotError, ValueError):
    """A model card is malformed or inconsistent. The message names the field, what was
    expected and what came."""


class UnknownNameError(OverplotError, KeyError):
    """A name that is not among those known: a model's state, input or output, a channel."""

    def __str__(self) -> str:  # KeyError quotes its argument; a message reads better plain
        return str(self.args[0]) if self.args else ""


class UnknownChannelError(UnknownNameError):
    """A channel name that is not known (or carries no known unit suffix)."""


class ChannelNameError(OverplotError, ValueError):
    """A channel name that breaks the naming rule: lower snake case ending in a unit."""


class AircraftError(OverplotError, ValueError):
    """An aircraft that cannot be made or flown as asked: an unknown name, a configuration
    out of range, a flight path the model does not offer."""


class TrimError(OverplotError, RuntimeError):
    """A trim did not converge. The message gives the residual."""


class DecodeError(OverplotError, ValueError):
    """Telemetry bytes that do not decode: a malformed datagram, Chapter 10 packet or setup
    record, or one outside the supported subset. The message names the field, what was
    expected and what came; ``reason`` is the short name a receiver counts it under."""

    def __init__(self, message: str, *, reason: str = "malformed") -> None:
        super().__init__(message)
        self.reason = reason


class ChannelMapError(OverplotError, ValueError):
    """A channel map (TOML) is malformed: the message names the entry, the field and its line."""


class SubscriptionClosedError(OverplotError, EOFError):
    """A data-pool subscription was closed and has nothing more to give."""


class RecordingError(OverplotError, ValueError):
    """A recording's log holds a line that is not one of its entries: the message names the
    file, the line number and what was wrong."""
