"""Frames of the serial protocol: pure encode/decode functions and a line splitter.

A frame is one line of printable ASCII: ``BODY*CCCC\\n`` where CCCC is the
CRC-16 (``crc.frame_checksum``) of BODY as 4 upper-case hex digits. Host frames
are ``SEQ NAME ARG...``; controller frames ``SEQ OK FIELD...``, ``SEQ ERR CODE
TEXT...``, ``SEQ BUSY`` or ``RESEND``. The host's two frames without a number are
the emergency stop ``! STOP`` (acknowledged ``! OK``) and the keep-alive ``! ALIVE``
(no reply); any other unnumbered host frame is a bad frame.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from chainfold.hardware.crc import frame_checksum
from chainfold.hardware.protocol import (
    ALIVE,
    ESTOP_TAG,
    MAX_FRAME,
    SEQ_MODULUS,
    Command,
    ReplyKind,
)

__all__ = [
    "FrameError",
    "CommandFrame",
    "ReplyFrame",
    "ESTOP",
    "KEEPALIVE",
    "encode_frame",
    "decode_frame",
    "encode_command",
    "decode_command",
    "encode_reply",
    "decode_reply",
    "LineSplitter",
    "next_seq",
]


#: A byte a frame body may not hold: control characters, DEL and above, and '*'.
_NOT_IN_BODY = re.compile(rb"[^\x20-\x29\x2b-\x7e]")
#: A byte a received line may not hold (the '*' before the checksum is split off first).
_NOT_PRINTABLE = re.compile(rb"[^\x20-\x7e]")


class FrameError(ValueError):
    """A frame that cannot be read: bad checksum, bad characters, bad layout."""


@dataclass(frozen=True)
class CommandFrame:
    """A host frame: ``seq`` None for the emergency stop."""

    seq: int | None
    name: str
    args: tuple[str, ...] = ()


#: The host's unnumbered frames: the emergency stop and the keep-alive.
ESTOP = CommandFrame(None, Command.STOP.value)
KEEPALIVE = CommandFrame(None, ALIVE)
_UNNUMBERED = (ESTOP, KEEPALIVE)


@dataclass(frozen=True)
class ReplyFrame:
    """A controller frame: ``seq`` None for RESEND and the stop acknowledgement."""

    seq: int | None
    kind: ReplyKind
    fields: tuple[str, ...] = ()

    def field_map(self) -> dict[str, str]:
        """The ``key=value`` fields as a mapping."""
        return dict(f.split("=", 1) for f in self.fields if "=" in f)


def next_seq(seq: int) -> int:
    """The sequence number after ``seq`` (1..9999, wrapping to 1)."""
    return seq % (SEQ_MODULUS - 1) + 1


def encode_frame(body: str) -> bytes:
    """``BODY*CCCC\\n`` as bytes; refuses characters a frame may not hold."""
    raw = body.encode("ascii")
    if _NOT_IN_BODY.search(raw):
        raise FrameError(f"frame body holds a control character or '*': {body!r}")
    if len(raw) + 5 > MAX_FRAME:
        raise FrameError(f"frame of {len(raw) + 5} bytes exceeds {MAX_FRAME}")
    return raw + b"*%04X\n" % frame_checksum(raw)


def decode_frame(line: bytes) -> str:
    """The body of one frame (without its newline), its checksum verified."""
    line = line.rstrip(b"\r\n")
    if len(line) > MAX_FRAME:
        raise FrameError(f"frame of {len(line)} bytes exceeds {MAX_FRAME}")
    body, star, check = line.rpartition(b"*")
    if not star or len(check) != 4:
        raise FrameError("frame has no checksum")
    try:
        expected = int(check, 16)
    except ValueError:
        raise FrameError("frame checksum is not hex") from None
    if _NOT_PRINTABLE.search(body):
        raise FrameError("frame holds a non-printable byte")
    if frame_checksum(body) != expected:
        raise FrameError("frame checksum mismatch")
    return body.decode("ascii")


def _parse_seq(token: str) -> int:
    if not token.isdigit() or not 0 < int(token) < SEQ_MODULUS:
        raise FrameError(f"bad sequence number {token!r}")
    return int(token)


def encode_command(frame: CommandFrame) -> bytes:
    tag = ESTOP_TAG if frame.seq is None else str(frame.seq)
    return encode_frame(" ".join((tag, frame.name, *frame.args)))


def decode_command(line: bytes) -> CommandFrame:
    tokens = decode_frame(line).split()
    if len(tokens) < 2:
        raise FrameError("a command frame needs a number and a name")
    if tokens[0] == ESTOP_TAG:
        frame = CommandFrame(None, tokens[1], tuple(tokens[2:]))
        if frame not in _UNNUMBERED:
            raise FrameError(f"unknown unnumbered frame {' '.join(tokens[1:])!r}")
        return frame
    return CommandFrame(_parse_seq(tokens[0]), tokens[1], tuple(tokens[2:]))


def encode_reply(frame: ReplyFrame) -> bytes:
    if frame.kind is ReplyKind.RESEND:
        return encode_frame(ReplyKind.RESEND.value)
    tag = ESTOP_TAG if frame.seq is None else str(frame.seq)
    return encode_frame(" ".join((tag, frame.kind.value, *frame.fields)))


def decode_reply(line: bytes) -> ReplyFrame:
    tokens = decode_frame(line).split()
    if tokens == [ReplyKind.RESEND.value]:
        return ReplyFrame(None, ReplyKind.RESEND)
    if len(tokens) < 2:
        raise FrameError("a reply frame needs a number and a kind")
    seq = None if tokens[0] == ESTOP_TAG else _parse_seq(tokens[0])
    try:
        kind = ReplyKind(tokens[1])
    except ValueError:
        raise FrameError(f"unknown reply kind {tokens[1]!r}") from None
    if kind is ReplyKind.RESEND:
        raise FrameError("RESEND carries no number")
    return ReplyFrame(seq, kind, tuple(tokens[2:]))


class LineSplitter:
    """Cuts a byte stream into lines; an over-long line comes out as one bad line.

    ``feed(data)`` returns the complete lines (without the newline) in order.
    """

    def __init__(self, max_line: int = MAX_FRAME) -> None:
        self._buffer = bytearray()
        self._max = max_line
        self._overflow = False

    def feed(self, data: bytes) -> list[bytes]:
        lines = []
        limit = self._max + 1
        while data:
            end = data.find(b"\n")
            chunk = data if end < 0 else data[:end]
            room = limit - len(self._buffer)
            if len(chunk) > room:  # the line outgrows a frame: it comes out as one bad line
                self._overflow = True
                chunk = chunk[: max(room, 0)]
            self._buffer += chunk
            if end < 0:
                break
            lines.append(b"\x00" * limit if self._overflow else bytes(self._buffer))
            self._buffer.clear()
            self._overflow = False
            data = data[end + 1 :]
        return lines

    @property
    def pending(self) -> bool:
        """Whether part of a line has arrived without its newline yet."""
        return bool(self._buffer) or self._overflow

    def clear(self) -> None:
        self._buffer.clear()
        self._overflow = False
