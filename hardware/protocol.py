"""Vocabulary of the host <-> controller protocol (docs/protocol.md): names, codes, limits.

Primitives only: the controller knows 1-Wire bytes and bits, the bus commutator,
the current sense and the motor; everything above (search, switches, folding)
runs on the host.
"""

from __future__ import annotations

from enum import StrEnum

PROTOCOL_VERSION = 3

#: Longest frame (bytes, newline excluded) either side accepts; longer is a bad frame.
MAX_FRAME = 160

#: Sequence numbers run 1..SEQ_MODULUS-1 and wrap to 1.
SEQ_MODULUS = 10000

#: A CURRENT reading is the mean over this many ms of device time (docs/protocol.md).
CURRENT_SAMPLE_MS = 2.0

#: The tag of the frames without a number: the host's ``! STOP`` (emergency stop, answered
#: ``! OK``) and ``! ALIVE`` (keep-alive, no reply).
ESTOP_TAG = "!"

#: The host's keep-alive frame ``! ALIVE``: a sign of life while a command is in flight.
ALIVE = "ALIVE"

#: No host byte for this long (ms of real time) while the bus carries power or the motor
#: runs: the controller cuts power and motor (HELLO reports it as ``quiet=``).
HOST_QUIET_MS = 1000


class Command(StrEnum):
    """Commands the controller executes, one at a time, in order."""

    HELLO = "HELLO"  # -> id=.. v=3 buses=C pmax=MS quiet=MS (always answered, takes over)
    STATUS = "STATUS"  # -> t=ms bus=data|power motor=off|fold|release enc=n
    OW_RESET = "OW_RESET"  # BUS -> presence 1|0
    OW_WRITE = "OW_WRITE"  # BUS HEX -> (nothing)
    OW_READ = "OW_READ"  # BUS COUNT -> HEX
    OW_TRIPLET = "OW_TRIPLET"  # BUS DIR -> ID CMP TAKEN
    OW_TRIPLETS = "OW_TRIPLETS"  # BUS COUNT DIRS_HEX -> IDS_HEX CMPS_HEX TAKEN_HEX
    OW_ACCESS = "OW_ACCESS"  # BUS HEX:R... -> P:HEX... (reset, write, read; ext=access)
    BUS = "BUS"  # DATA | POWER POLS MAX_MS (P or - per bus)
    CURRENT = "CURRENT"  # -> mA per bus
    WAIT = "WAIT"  # MS
    MOTOR = "MOTOR"  # FOLD TARGET TIMEOUT_MS DUTY | RELEASE TIMEOUT_MS -> enc=n
    ENCODER = "ENCODER"  # -> n
    STOP = "STOP"  # motor off, bus to data


#: The HELLO field listing the optional commands a controller offers (comma-separated);
#: a controller without it offers none, and hosts ignore names they do not know.
EXTENSIONS_FIELD = "ext"
#: The extension that offers ``OW_ACCESS`` (docs/protocol.md "Transactions: OW_ACCESS").
ACCESS_EXTENSION = "access"
#: ``OW_ACCESS`` limits: accesses per frame, bytes each writes and reads.
MAX_ACCESSES = 7
MAX_ACCESS_WRITE = 16
MAX_ACCESS_READ = 8


class ReplyKind(StrEnum):
    OK = "OK"
    ERR = "ERR"
    BUSY = "BUSY"  # keep-alive while a long command runs
    RESEND = "RESEND"  # the controller could not read the last frame


class ErrorCode(StrEnum):
    """Error codes a controller replies with (``<seq> ERR CODE text``)."""

    BAD_COMMAND = "BAD_COMMAND"  # unknown command or bad arguments
    BUS_MODE = "BUS_MODE"  # a 1-Wire command while the bus carries power
    NEED_RESET = "NEED_RESET"  # 1-Wire traffic after a power phase without a reset
    NO_BUS = "NO_BUS"  # bus index out of range
    POWER_LIMIT = "POWER_LIMIT"  # power-on time asked above the device's limit, or reached
    STALL = "STALL"  # motor stopped: the encoder did not move
    TIMEOUT = "TIMEOUT"  # motor did not reach its target in time
    STOPPED = "STOPPED"  # ended by an emergency stop, a new host's HELLO or a silent host
    BUSY = "BUSY"  # a numbered command arrived while another runs


class BusMode(StrEnum):
    DATA = "data"
    POWER = "power"


class MotorMode(StrEnum):
    OFF = "off"
    FOLD = "fold"
    RELEASE = "release"


class Polarity(StrEnum):
    """What ``BUS POWER`` asks of each bus (docs/hardware.md "The strap circuit").

    The commutator switches a bus's one line from data (5 V) to power (V_bus) with the
    same polarity; which strap of a particle heats follows from its rungs' latches alone.
    """

    POWER = "P"  # this bus carries power
    OFF = "-"  # this bus stays in data mode (unpowered)
