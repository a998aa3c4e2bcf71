"""The host end of the serial link: numbered, checksummed commands, one in flight.

``Link.command`` sends a frame and waits for its reply: a BUSY keep-alive
extends the wait (up to a bound: the command's own device time plus
``DriverSettings.busy_margin_s``), a bad or missing reply or a RESEND request makes it
send the same frame again (the controller answers a repeated number from its cache, so
nothing runs twice), and an ERR reply becomes a typed exception. While it waits, the
host sends ``! ALIVE`` every ``DriverSettings.keepalive_s``: a controller that hears
nothing from its host for its ``quiet`` limit cuts SMA power and stops the motor
(docs/protocol.md "Host loss and takeover"). A line that keeps
answering garbled frames is noisy, not dead: it gets a larger resend budget
(``DriverSettings.noisy_retries``), and batch commands shrink their frames while
resends happen (``client.LinkMaster``).
``Link.emergency_stop`` may be called from any thread while a command waits:
it bypasses the queue and is written at once, three times.
"""

from __future__ import annotations

import contextlib
import random
import threading
import time
from collections import deque

import serial

from chainfold.hardware.errors import (
    DeviceFault,
    DeviceTimeout,
    EmergencyStopped,
    LinkError,
    PortError,
)
from chainfold.hardware.framing import (
    CommandFrame,
    FrameError,
    LineSplitter,
    ReplyFrame,
    decode_reply,
    encode_command,
    next_seq,
)
from chainfold.hardware.protocol import SEQ_MODULUS, Command, ErrorCode, ReplyKind
from chainfold.hardware.settings import DriverSettings

__all__ = ["Link", "open_port"]

try:  # tcdrain on a pty whose other end is gone raises termios.error, which is no OSError
    from termios import error as _TermiosError
except ImportError:  # not POSIX
    _TermiosError = OSError

_GARBLED = b"\x00"  # stands for a line whose newline was lost: it fails to decode
_SHORTEST_WAIT_S = 0.003  # no wait for more bytes is shorter than this
_READ_POLL_S = 0.004  # a read returns after this at the latest, so short waits stay short
#: The host's keep-alive: an unnumbered frame the controller takes as a sign of life only.
ALIVE_FRAME = encode_command(CommandFrame(None, "ALIVE"))


def open_port(url: str, settings: DriverSettings) -> serial.SerialBase:
    """Open a device path or a pyserial URL (``chainfoldsim://...`` included).

    A device path is opened exclusively (pyserial's ``exclusive=True``, an flock on the
    port), so another program that honours it cannot open it alongside; chainfold's own
    sessions also hold a PortLock (docs/hardware.md "One user at a time").
    """
    import chainfold.hardware  # noqa: F401  (registers the chainfoldsim:// scheme)

    options = {"exclusive": True} if "://" not in url else {}
    try:
        return serial.serial_for_url(
            url, baudrate=settings.baudrate, timeout=_READ_POLL_S, **options
        )
    except (serial.SerialException, ValueError) as error:
        text = " ".join(str(error).split())
        if "exclusively lock" in text:
            raise PortError(
                f"port {url} is in use by another program (it holds the port's exclusive lock)"
            ) from None
        raise PortError(f"cannot open port {url}: {text}") from None


class Link:
    """Commands over one open serial port (a real port, a pty or the simulator)."""

    def __init__(self, port: serial.SerialBase, settings: DriverSettings | None = None) -> None:
        self.port = port
        self.settings = settings or DriverSettings()
        self._write_lock = threading.Lock()
        self._splitter = LineSplitter()
        self._lines: deque[bytes] = deque()
        self._seq = random.randrange(1, SEQ_MODULUS)
        self.lost = False
        self.resends = 0  # frames sent again, for diagnostics
        self._recent_tries: deque[int] = deque(maxlen=16)  # sends per recent command
        self._round_trips: deque[float] = deque(maxlen=16)  # s, recent one-try commands
        self.stop_acks = 0
        self.keepalives = 0  # ! ALIVE frames sent, for diagnostics
        self._last_write = time.monotonic()
        # lowered by the handshake to half the controller's announced quiet limit
        self.keepalive_s = self.settings.keepalive_s
        # the in-process virtual chain's direct path: frames as objects, no bytes
        self._direct = getattr(port, "execute", None)

    @property
    def name(self) -> str:
        return str(self.port.port)

    def close(self) -> None:
        self.port.close()

    # -- bytes ----------------------------------------------------------------------------
    def _write(self, data: bytes) -> None:
        with self._write_lock:
            try:
                self.port.write(data)
                self.port.flush()
            except (serial.SerialException, OSError, _TermiosError) as error:
                raise LinkError(f"writing to {self.name} failed: {error}") from None
            self._last_write = time.monotonic()

    def _keep_alive(self) -> None:
        """``! ALIVE`` when the host has written nothing for ``keepalive_s``."""
        if time.monotonic() - self._last_write >= self.keepalive_s:
            self.keepalives += 1
            self._write(ALIVE_FRAME)

    def _read_line(self, deadline: float) -> bytes | None:
        """The next line, None when ``deadline`` passes, or ``_GARBLED`` when part of a line
        came and then nothing for ``frame_gap_s`` (its newline was lost to noise).
        Keeps the controller's host watchdog fed meanwhile (``_keep_alive``)."""
        last_byte = None
        while not self._lines:
            self._keep_alive()
            now = time.monotonic()
            gap = now - last_byte if last_byte is not None else 0.0
            if self._splitter.pending and gap >= self._frame_gap():
                self._splitter.clear()
                return _GARBLED
            if now >= deadline:
                return None
            try:
                data = self.port.read(max(1, self.port.in_waiting))
            except (serial.SerialException, OSError) as error:
                raise LinkError(f"reading from {self.name} failed: {error}") from None
            if data:
                last_byte = time.monotonic()
                self._lines.extend(self._splitter.feed(data))
        return self._lines.popleft()

    def _round_trip(self) -> float | None:
        """The median round trip of recent one-try commands, s (None before any)."""
        if not self._round_trips:
            return None
        return sorted(self._round_trips)[len(self._round_trips) // 2]

    def _frame_gap(self) -> float:
        """Silence after part of a line that means its newline was lost: three round trips,
        at most ``frame_gap_s`` (a USB adapter's latency shows in the round trip too)."""
        trip = self._round_trip()
        if trip is None:
            return self.settings.frame_gap_s
        return min(self.settings.frame_gap_s, max(_SHORTEST_WAIT_S, 3 * trip))

    def _try_timeout(self, explicit: float | None, slow: bool) -> float:
        """How long one try waits for its reply.

        An explicit timeout, a command the device reported BUSY with, or a try after one
        that heard nothing at all wait the full ``reply_timeout_s``; other tries wait ten
        recent round trips (at least ``min_reply_timeout_s``), so a frame lost to noise is
        sent again quickly without mistaking a slow device for a dead one.
        """
        if explicit is not None:
            return explicit
        full = self.settings.reply_timeout_s
        trip = self._round_trip()
        if slow or trip is None:
            return full
        return min(full, max(self.settings.min_reply_timeout_s, 10 * trip))

    def flush_input(self) -> None:
        """Forget whatever the device sent before now."""
        with contextlib.suppress(serial.SerialException, OSError):
            self.port.reset_input_buffer()
        self._splitter.clear()
        self._lines.clear()

    # -- commands -------------------------------------------------------------------------
    def command(
        self,
        name: Command,
        *args: object,
        timeout_s: float | None = None,
        retries: int | None = None,
        device_ms: float = 0.0,
    ) -> ReplyFrame:
        """Run one command; returns its OK reply or raises a DeviceError subclass.

        ``device_ms`` is the longest the command may run on the device clock (a WAIT's
        time, a motor run's timeout): BUSY keep-alives extend the wait up to that plus
        ``busy_margin_s`` of real time, no longer (a controller stuck in a command, or one
        that answers BUSY to everything, ends in DeviceTimeout instead of a hang).
        After the device went silent or stuck the link counts as lost: every later
        command fails at once (only ``emergency_stop`` is still written).
        """
        if self.lost:
            raise DeviceTimeout(f"{self.name} stopped answering earlier; reconnect")
        self._seq = next_seq(self._seq)
        seq = self._seq
        if self._direct is not None:
            return self._direct_command(name, CommandFrame(seq, name.value, tuple(map(str, args))))
        frame = encode_command(CommandFrame(seq, name.value, tuple(str(a) for a in args)))
        allowed = self.settings.retries if retries is None else retries
        tries, quiet, heard_frame, garbled, slow, busy = 0, 0, False, False, False, False
        self._write(frame)
        sent = time.monotonic()
        busy_until = sent + self.busy_bound_s(device_ms)
        deadline = sent + self._try_timeout(timeout_s, slow)
        while True:
            line = self._read_line(deadline)
            resend = line is None
            quiet = quiet + 1 if line is None else 0
            slow = line is None  # heard nothing: the next try waits the full timeout
            if quiet > self.settings.silent_tries:
                self.lost = True
                raise DeviceTimeout(
                    f"no answer from {self.name} to {name.value}: the device went silent"
                    if heard_frame or tries > quiet
                    else f"no answer from {self.name} to {name.value} after {tries + 1} tries"
                )
            if line is not None and line.strip():
                try:
                    reply = decode_reply(line)
                except FrameError:
                    resend = garbled = True
                else:
                    heard_frame = True
                    if reply.kind is ReplyKind.RESEND:
                        resend = garbled = True
                    elif reply.seq is None:
                        self.stop_acks += 1
                    elif reply.seq != seq:
                        pass  # a late answer to an earlier frame
                    elif reply.kind is ReplyKind.BUSY:
                        busy = True
                        if time.monotonic() > busy_until:
                            self.lost = True
                            raise DeviceTimeout(
                                f"{self.name} kept answering BUSY to {name.value} for "
                                f"{time.monotonic() - sent:.1f} s (at most "
                                f"{self.busy_bound_s(device_ms):.1f} s): the controller is "
                                "stuck in a command; reset or power-cycle it"
                            )
                        deadline = time.monotonic() + self._try_timeout(timeout_s, busy)
                    elif reply.kind is ReplyKind.OK:
                        self._recent_tries.append(tries + 1)
                        if tries == 0 and not busy:
                            self._round_trips.append(time.monotonic() - sent)
                        return reply
                    else:
                        raise self._refusal(name, reply)
            if not resend:
                continue
            tries += 1
            # Garbled answers (or RESEND requests) show a live device on a noisy line: keep
            # resending up to the larger budget of a noisy line rather than giving up.
            if tries > (max(allowed, self.settings.noisy_retries) if garbled else allowed):
                if line is None:
                    raise DeviceTimeout(
                        f"no answer from {self.name} to {name.value} after {tries} tries"
                    )
                raise LinkError(
                    f"{name.value} could not be delivered intact to {self.name} after {tries} tries"
                )
            self.resends += 1
            self._write(b"\n" + frame)  # the newline ends any partial line first
            deadline = time.monotonic() + self._try_timeout(timeout_s, slow or busy)

    def _direct_command(self, name: Command, frame: CommandFrame) -> ReplyFrame:
        """A command over the in-process virtual chain's direct path: its reply at once, as
        the controller built it; no reply means the controller went silent."""
        reply = self._direct(frame)
        if reply is None:
            self.lost = True
            raise DeviceTimeout(
                f"no answer from {self.name} to {name.value}: the device went silent"
            )
        if reply.kind is ReplyKind.OK:
            return reply
        raise self._refusal(name, reply)

    def busy_bound_s(self, device_ms: float = 0.0) -> float:
        """The longest (real s) a command running ``device_ms`` on the device may stay BUSY."""
        return max(device_ms, 0.0) / 1000.0 + self.settings.busy_margin_s

    @property
    def frame_loss(self) -> float:
        """The share of frames that needed sending again over the last commands (0..1)."""
        if not self._recent_tries:
            return 0.0
        return 1.0 - len(self._recent_tries) / sum(self._recent_tries)

    @staticmethod
    def _refusal(name: Command, reply: ReplyFrame) -> DeviceFault:
        code = reply.fields[0] if reply.fields else "?"
        detail = " ".join(reply.fields[1:])
        text = f"device refused {name.value}: {code}" + (f" ({detail})" if detail else "")
        if code == ErrorCode.STOPPED.value:
            why = {
                "host silent": "the controller heard nothing from this host for its quiet limit",
                "taken over": "another host took the controller over (HELLO)",
            }.get(detail, "an emergency stop")
            return EmergencyStopped(f"{name.value} ended by {why}; motor and power are off", code)
        return DeviceFault(text, code, reply.field_map())

    def emergency_stop(self) -> None:
        """Motor and power off now: written at once, bypassing the command queue."""
        frame = encode_command(CommandFrame(None, Command.STOP.value))
        for _ in range(3):
            self._write(b"\n" + frame)
