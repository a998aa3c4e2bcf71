"""The virtual controller: the protocol's device side over the simulated hardware.

``VirtualController.serve`` reads frames from a byte port, executes one command
at a time on the simulated buses, chains and motor (one ``Spool`` moves them, as for
the firmware co-simulation), and answers (docs/protocol.md, protocol 3). Simulated
time advances by each primitive's duration (paced to real time / speed); the device
enforces its own limits: the power-on limit, the motor timeout and stall stop, motor
and power off after every error, and while a command runs it still reads the host:

- ``! STOP`` ends it (``! OK``, then ``SEQ ERR STOPPED``); ``! ALIVE`` is a sign of life;
- a ``HELLO`` (a new host) ends it with ``SEQ ERR STOPPED taken over``, then is answered;
- a resend of its number is answered ``BUSY``, any other number ``ERR BUSY``.

Host loss: every host byte (good, corrupt or a keep-alive) is a sign of life. No byte
for ``host_quiet_ms`` of real time while the bus carries power or the motor runs, or
the host side of the port closing (a pty's EIO/HUP), cuts power and motor at once; a
running command ends ``SEQ ERR STOPPED host silent`` (or ``host gone``) that nobody
may hear, and the controller serves on for the next host.
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Callable
from typing import Protocol

import numpy as np

from chainfold.hardware.framing import (
    ESTOP,
    KEEPALIVE,
    CommandFrame,
    FrameError,
    LineSplitter,
    ReplyFrame,
    decode_command,
    encode_reply,
)
from chainfold.hardware.protocol import (
    ACCESS_EXTENSION,
    EXTENSIONS_FIELD,
    MAX_ACCESS_READ,
    MAX_ACCESS_WRITE,
    MAX_ACCESSES,
    PROTOCOL_VERSION,
    BusMode,
    Command,
    ErrorCode,
    MotorMode,
    Polarity,
    ReplyKind,
)
from chainfold.hardware.rom import random_roms
from chainfold.hardware.sim.bus import BitMaster, Ds2413Node, SimBus
from chainfold.hardware.sim.chain import SimChain
from chainfold.hardware.sim.config import BusModel, SimConfig
from chainfold.hardware.sim.fast_bus import FastBus
from chainfold.hardware.sim.faults import line_noise
from chainfold.hardware.sim.mechanics import ChainMechanics
from chainfold.hardware.sim.serving import serve_loop
from chainfold.hardware.sim.spool import Spool
from chainfold.hardware.sim.state import snapshot

__all__ = ["BytePort", "VirtualController", "DEVICE_ID", "build_world"]

#: What the virtual controller calls itself in the handshake (a real one: "chainfold").
DEVICE_ID = "chainfold-sim"
#: Largest simulated step (ms) between two looks at the input and the mechanics.
MAX_STEP_MS = 5.0
MAX_WAIT_MS = 600_000.0
MAX_OW_BYTES = 32
#: The refusal of a malformed OW_ACCESS transaction (the firmware's words too).
ACCESS_FORM = (
    f"an access is HEX:COUNT (0..{MAX_ACCESS_WRITE} bytes written, 0..{MAX_ACCESS_READ} read)"
)
EPS = 1e-9


class BytePort(Protocol):
    """What the controller serves on. A port may also offer ``hangup() -> bool``: True
    once after the host side closed (hardware/sim/ports.py ``FdPort``)."""

    def read(self, timeout: float) -> bytes:
        """Whatever bytes arrive within ``timeout`` seconds (b'' if none)."""

    def write(self, data: bytes) -> None: ...


def _bits_hex(bits: list[int], size: int) -> str:
    """Bits (first = LSB of the first byte) as upper-case hex of ``size`` bytes."""
    return sum(b << i for i, b in enumerate(bits)).to_bytes(size, "little").hex().upper()


def _argument(args: list[str], index: int, low: float, high: float, kind, what: str):
    """Argument ``index`` of a command as ``kind``, within [low, high], or a refusal."""
    try:
        value = kind(args[index])
    except (IndexError, ValueError):
        raise _Refused(ErrorCode.BAD_COMMAND, f"argument {index + 1} must be {what}") from None
    if not low <= value <= high:
        raise _Refused(ErrorCode.BAD_COMMAND, f"argument {index + 1} out of range")
    return value


class _Refused(Exception):
    def __init__(self, code: ErrorCode, *fields: str) -> None:
        super().__init__(code.value)
        self.code = code
        self.fields = fields


class _Ended(Exception):
    """The running command ends ``ERR STOPPED`` with ``why``: an emergency stop
    (``acknowledge``: ``! OK`` first), a new host's HELLO, a silent or gone host."""

    def __init__(self, *why: str, acknowledge: bool = False) -> None:
        super().__init__(" ".join(why))
        self.why = why
        self.acknowledge = acknowledge


class _Silenced(Exception):
    """The silent-after fault struck: the controller stops talking."""


def _particle_counts(config: SimConfig, rng: np.random.Generator):
    """Counts each particle takes: the profile's for the edge, scattered by up to
    +-``scatter_counts`` (the paper measured +-2 cycles per deformation)."""
    cpp = config.profile.counts_for_edge(config.edge_mm)
    spread = config.scatter_counts
    if spread == 0:
        return cpp
    return cpp + rng.uniform(-spread, spread, config.particles)


def build_world(config: SimConfig) -> tuple[list[SimChain], list[SimBus | FastBus]]:
    """The display of ``config``: its chains (rungs top to bottom) and each chain's bus
    (the same nodes in the order the bus sees them), the same for every controller.

    The buses are transaction-level (``FastBus``) unless ``config.bus_model`` asks for the
    bit-level ``SimBus``: both show the same wire (tests/hardware/sim/test_hw_fast_bus.py)."""
    profile = config.profile
    faults = config.faults
    rng = np.random.default_rng(config.seed)
    rungs = config.particles + 1
    roms = random_roms(rng, rungs * config.chains)
    chains, buses = [], []
    for j in range(config.chains):
        nodes = [
            Ds2413Node(roms[j * rungs + i], alive=(j, i) not in faults.dead_nodes)
            for i in range(rungs)
        ]
        chains.append(
            SimChain(
                nodes,
                _particle_counts(config, np.random.default_rng([config.seed, 3, j])),
                profile,
                strap_ma=config.strap_currents_ma(j),
                stuck=frozenset(p for c, p in faults.stuck_straps if c == j),
                mechanics=ChainMechanics(config.edge_mm, profile) if config.mechanics else None,
                partial_unfold=config.partial_unfold,
                resets=frozenset(i for c, i in faults.reset_rungs if c == j),
            )
        )
        wired = list(nodes)
        rng.shuffle(wired)  # the bus does not know the chain's order
        buses.append(SimBus(wired) if config.bus_model is BusModel.BITS else FastBus(wired))
    return chains, buses


def master_of(bus: SimBus | FastBus) -> BitMaster | FastBus:
    """The master's byte and triplet primitives on ``bus`` (a FastBus offers its own)."""
    return BitMaster(bus) if isinstance(bus, SimBus) else bus


class VirtualController:
    """The simulated MCU with its buses, chains and motor (one instance per display)."""

    def __init__(
        self,
        config: SimConfig,
        port: BytePort,
        on_change: Callable[[dict], None] | None = None,
    ) -> None:
        self.config = config
        self.port = port
        self.on_change = on_change
        self.chains, self.buses = build_world(config)
        self.masters = [master_of(bus) for bus in self.buses]
        self.spool = Spool(config, self.chains)
        self._host_noise, self._device_noise = line_noise(config.seed, config.faults)
        self.time_ms = 0.0
        self.bus_mode = BusMode.DATA
        self.power_ms = 0.0
        self.power_limit_ms = 0.0
        self.need_reset = [False] * config.chains
        self._first_reset = [True] * config.chains
        self.silent = False
        self._splitter = LineSplitter()
        self._pending: deque[bytes] = deque()
        self._last_seq: int | None = None
        self._last_reply: ReplyFrame | None = None
        self._running_seq: int | None = None
        self._real_debt = 0.0
        self._last_keepalive = 0.0
        self._host_seen = time.monotonic()
        self._host_gone = False
        self._host_waiting = False
        self._handlers = {
            Command.HELLO: self._hello,
            Command.STATUS: self._status,
            Command.OW_RESET: self._ow_reset,
            Command.OW_WRITE: self._ow_write,
            Command.OW_READ: self._ow_read,
            Command.OW_TRIPLET: self._ow_triplet,
            Command.OW_TRIPLETS: self._ow_triplets,
            Command.OW_ACCESS: self._ow_access,
            Command.BUS: self._bus,
            Command.CURRENT: self._current,
            Command.WAIT: self._wait,
            Command.MOTOR: self._motor,
            Command.ENCODER: self._encoder,
            Command.STOP: self._stop,
        }

    # -- ground truth ---------------------------------------------------------------------
    @property
    def motor(self) -> MotorMode:
        return self.spool.motor

    def snapshot(self) -> dict:
        """The state-file content (hardware/sim/state.py ``snapshot``)."""
        return snapshot(
            self.chains,
            motor=self.spool.motor,
            bus=self.bus_mode,
            sim_time_ms=self.time_ms,
            encoder=self.reported_encoder(),
            silent=self.silent,
        )

    def reported_encoder(self) -> int:
        return int(math.floor(self.spool.encoder + EPS))

    def _publish(self) -> None:
        if self.on_change is not None:
            self.on_change(self.snapshot())

    # -- the serving loop -----------------------------------------------------------------
    def serve(self, stop: Callable[[], bool]) -> None:
        """Serve until ``stop()`` is true; leaves motor and power off (``serve_loop``)."""
        serve_loop(stop, lambda: self.step(0.05, stop), self._publish, self.shut_down)

    def step(
        self, timeout: float, stop: Callable[[], bool] = lambda: False, host_waiting: bool = False
    ) -> None:
        """Read what the host sent (waiting up to ``timeout`` s) and run those commands.

        ``host_waiting``: the host is inside this call (the in-process link runs the
        controller in its writing thread), so it cannot fall silent meanwhile.
        """
        self._host_waiting = host_waiting
        try:
            self._read(timeout)
            while self._pending and not stop():
                self._handle(self._pending.popleft())
            if self._host_lost() and self._active():
                self._all_off()
                self._publish()
        finally:
            self._host_waiting = False

    def shut_down(self) -> None:
        """Motor and power off, and the final state published."""
        self._all_off()
        self._publish()

    def _read(self, timeout: float) -> None:
        """The host's bytes into lines; any byte is a sign of life, a hang-up is noted."""
        data = self.port.read(timeout)
        hangup = getattr(self.port, "hangup", None)
        if hangup is not None and hangup():
            self._host_gone = True
            self._splitter.clear()  # a new host starts afresh
        if not data or self.silent:
            return
        self._host_seen = time.monotonic()
        self._pending.extend(self._splitter.feed(self._host_noise(data)))

    def _host_lost(self) -> str | None:
        """'gone' once after the host side closed, 'silent' while no host byte came for
        host_quiet_ms of real time, else None."""
        if self._host_gone:
            self._host_gone = False
            return "gone"
        quiet_ms = (time.monotonic() - self._host_seen) * 1000.0
        if not self._host_waiting and quiet_ms > self.config.host_quiet_ms:
            return "silent"
        return None

    def _active(self) -> bool:
        """The bus carries power or the motor runs: what a lost host must not leave on."""
        return self.bus_mode is BusMode.POWER or self.spool.motor is not MotorMode.OFF

    def _send(self, frame: ReplyFrame) -> None:
        if not self.silent:
            self.port.write(self._device_noise(encode_reply(frame)))

    def _handle(self, line: bytes) -> None:
        """One line while no command runs."""
        if self.silent or not line.strip():
            return
        try:
            frame = decode_command(line)
        except FrameError:
            self._send(ReplyFrame(None, ReplyKind.RESEND))
            return
        if frame == ESTOP:
            self._all_off()
            self._send(ReplyFrame(None, ReplyKind.OK))
            self._publish()
            return
        if frame == KEEPALIVE:
            return
        if frame.seq == self._last_seq and frame.name != Command.HELLO.value:
            self._send(self._last_reply)  # a resend: answer again, do not execute twice
            return
        reply = self._run(frame)
        if reply is None:
            return
        self._last_seq, self._last_reply = frame.seq, reply
        self._send(reply)
        self._publish()

    def execute(self, frame: CommandFrame) -> ReplyFrame | None:
        """One numbered command handed over in process, as a frame object instead of bytes
        (``protocol_chainfoldsim``'s direct path): executed as ``_handle`` executes a
        decoded line, its reply returned instead of sent; None when the controller is
        silent. Bytes the host's other threads wrote meanwhile (an emergency stop) are
        served first, and the running command still polls for them."""
        self._host_waiting = True
        try:
            self._read(0)
            while self._pending:
                self._handle(self._pending.popleft())
            if self.silent:
                return None
            reply = self._run(frame)
            if reply is not None:
                self._last_seq, self._last_reply = frame.seq, reply
                self._publish()
            return reply
        finally:
            self._host_waiting = False

    def _run(self, frame: CommandFrame) -> ReplyFrame | None:
        self._running_seq = frame.seq
        self._last_keepalive = time.monotonic()
        try:
            self._check_silence()
            try:
                handler = self._handlers[frame.name]  # str keys find the StrEnum's
            except KeyError:
                raise _Refused(ErrorCode.BAD_COMMAND, f"unknown command {frame.name}") from None
            fields = handler(list(frame.args))
            return ReplyFrame(frame.seq, ReplyKind.OK, tuple(fields))
        except _Refused as refusal:
            self._all_off()
            return ReplyFrame(frame.seq, ReplyKind.ERR, (refusal.code.value, *refusal.fields))
        except _Ended as ended:
            self._all_off()
            if ended.acknowledge:
                self._send(ReplyFrame(None, ReplyKind.OK))
            return ReplyFrame(frame.seq, ReplyKind.ERR, (ErrorCode.STOPPED.value, *ended.why))
        except _Silenced:
            return None
        finally:
            self._running_seq = None

    def _poll(self) -> None:
        """Look at the input while a command runs: a stop, a new host's HELLO or a lost
        host end it; a resend of it is answered BUSY, another number ERR BUSY."""
        self._read(0)
        while self._pending:
            line = self._pending[0]
            try:
                frame = decode_command(line) if line.strip() else None
            except FrameError:
                frame = None  # the host resends the running command on its own timeout
            if frame is not None and frame.name == Command.HELLO.value and frame.seq:
                raise _Ended("taken", "over")  # the HELLO stays queued: it runs next
            self._pending.popleft()
            if frame is None or frame == KEEPALIVE:
                continue
            if frame == ESTOP:
                raise _Ended(acknowledge=True)
            if frame.seq == self._running_seq:
                self._send(ReplyFrame(frame.seq, ReplyKind.BUSY))
            else:
                self._send(ReplyFrame(frame.seq, ReplyKind.ERR, (ErrorCode.BUSY.value,)))
        lost = self._host_lost()
        if lost and self._active():
            raise _Ended("host", lost)

    # -- time -----------------------------------------------------------------------------
    def _check_silence(self) -> None:
        limit = self.config.faults.silent_after_ms
        if limit is not None and self.time_ms >= limit:
            self.silent = True
            self._all_off()  # the hardware watchdog of a hung controller
            self._publish()
            raise _Silenced

    def _tick(self, dt: float) -> None:
        """Let ``dt`` ms of simulated time pass: heat straps, turn the motor, enforce
        limits, pace, poll."""
        self.time_ms += dt
        changed = self.spool.advance(dt)
        if self.bus_mode is BusMode.POWER:
            self.power_ms += dt
            if self.power_ms > self.power_limit_ms + EPS:
                raise _Refused(ErrorCode.POWER_LIMIT, f"on_ms={self.power_ms:.0f}")
        if changed:
            self._publish()
        self._check_silence()
        self._pace(dt)
        self._poll()

    def _spend(self, duration: float) -> None:
        remaining = duration
        while remaining > EPS:
            dt = min(remaining, self._step_ms())
            self._tick(dt)
            remaining -= dt

    def _step_ms(self) -> float:
        """The longest simulated step now: MAX_STEP_MS while anything can happen within it
        (the motor turns, the bus carries power, real time paces the clock); unpowered
        with the motor off at speed max nothing can (the heat model is exact for any
        step), so one step reaches the next event: the silent-after fault, if any."""
        if (
            self.spool.drive is not MotorMode.OFF
            or self.bus_mode is BusMode.POWER
            or not math.isinf(self.config.speed)
        ):
            return MAX_STEP_MS
        limit = self.config.faults.silent_after_ms
        if limit is not None and limit > self.time_ms:
            return max(limit - self.time_ms, EPS)
        return math.inf

    def _pace(self, dt: float) -> None:
        if math.isinf(self.config.speed):
            return
        self._real_debt += dt / self.config.speed / 1000.0
        if self._real_debt >= 0.002:
            start = time.monotonic()
            time.sleep(self._real_debt)
            self._real_debt -= time.monotonic() - start
        now = time.monotonic()
        if now - self._last_keepalive >= self.config.keepalive_s:
            self._last_keepalive = now
            self._send(ReplyFrame(self._running_seq, ReplyKind.BUSY))

    def _set_motor(self, mode: MotorMode, duty: float = 0.0) -> None:
        self.spool.set_drive(mode, duty)

    def _all_off(self) -> None:
        self._set_motor(MotorMode.OFF)
        if self.bus_mode is BusMode.POWER:
            self.need_reset = [True] * len(self.buses)
        self.bus_mode = BusMode.DATA
        self.spool.set_power([False] * len(self.buses))

    # -- argument parsing -----------------------------------------------------------------
    @staticmethod
    def _int(args: list[str], index: int, low: float, high: float) -> int:
        return _argument(args, index, low, high, int, "a whole number")

    @staticmethod
    def _float(args: list[str], index: int, low: float, high: float) -> float:
        return _argument(args, index, low, high, float, "a number")

    def _one_wire_bus(self, args: list[str]) -> int:
        try:
            index = int(args[0])
        except (IndexError, ValueError):
            raise _Refused(ErrorCode.BAD_COMMAND, "a bus number comes first") from None
        if not 0 <= index < len(self.buses):
            raise _Refused(ErrorCode.NO_BUS, f"bus={index}")
        if self.bus_mode is not BusMode.DATA:
            raise _Refused(ErrorCode.BUS_MODE, "bus carries power")
        return index

    def _synced_bus(self, args: list[str]) -> int:
        index = self._one_wire_bus(args)
        if self.need_reset[index]:
            raise _Refused(ErrorCode.NEED_RESET, f"bus={index}")
        return index

    # -- commands -------------------------------------------------------------------------
    def _hello(self, args: list[str]) -> list[str]:
        # kept short: the handshake must get through a noisy line too
        return [
            f"id={DEVICE_ID}",
            f"v={PROTOCOL_VERSION}",
            f"buses={len(self.buses)}",
            f"pmax={self.config.profile.max_power_on_ms:g}",
            f"quiet={self.config.host_quiet_ms:g}",
            *([f"{EXTENSIONS_FIELD}={ACCESS_EXTENSION}"] if self.config.access else []),
        ]

    def _status(self, args: list[str]) -> list[str]:
        return [
            f"t={self.time_ms:.3f}",
            f"bus={self.bus_mode.value}",
            f"motor={self.spool.motor.value}",
            f"enc={self.reported_encoder()}",
        ]

    def _ow_reset(self, args: list[str]) -> list[str]:
        index = self._one_wire_bus(args)
        return ["1" if self._reset_pulse(index) else "0"]

    def _reset_pulse(self, index: int) -> bool:
        """A reset pulse on bus ``index``; its presence."""
        self._spend(self._reset_ms(index))
        self._reset_done(index)
        return self.masters[index].reset()

    def _reset_ms(self, index: int) -> float:
        """What the next reset pulse on bus ``index`` takes: the master's first
        initialisation, the re-synchronisation of every master after a power phase, or a
        plain pulse."""
        if self._first_reset[index]:
            return self.config.profile.t_first_init_ms
        if self.need_reset[index]:
            return self.config.profile.t_reset_ms
        return self.config.byte_ms

    def _reset_done(self, index: int) -> None:
        """After a reset pulse: initialised, and every master re-synchronised."""
        if not self._first_reset[index] and self.need_reset[index]:
            self.need_reset = [False] * len(self.buses)
        self._first_reset[index] = False
        self.need_reset[index] = False

    def _ow_write(self, args: list[str]) -> list[str]:
        index = self._synced_bus(args)
        try:
            data = bytes.fromhex(args[1])
        except (IndexError, ValueError):
            raise _Refused(ErrorCode.BAD_COMMAND, "bytes must be hex") from None
        if not 1 <= len(data) <= MAX_OW_BYTES:
            raise _Refused(ErrorCode.BAD_COMMAND, f"1..{MAX_OW_BYTES} bytes")
        self._spend(len(data) * self.config.byte_ms)
        self.masters[index].write(data)
        return []

    def _ow_read(self, args: list[str]) -> list[str]:
        index = self._synced_bus(args)
        count = self._int(args, 1, 1, MAX_OW_BYTES)
        self._spend(count * self.config.byte_ms)
        return [self.masters[index].read(count).hex().upper()]

    def _ow_triplet(self, args: list[str]) -> list[str]:
        index = self._synced_bus(args)
        direction = self._int(args, 1, 0, 1)
        self._spend(3 * self.config.byte_ms / 8)
        return [str(b) for b in self.masters[index].triplet(direction)]

    def _ow_triplets(self, args: list[str]) -> list[str]:
        index = self._synced_bus(args)
        count = self._int(args, 1, 1, 64)
        try:
            directions = int.from_bytes(bytes.fromhex(args[2]), "little")
        except (IndexError, ValueError):
            raise _Refused(ErrorCode.BAD_COMMAND, "directions must be hex") from None
        self._spend(count * 3 * self.config.byte_ms / 8)
        results = [self.masters[index].triplet(directions >> i & 1) for i in range(count)]
        size = (count + 7) // 8
        return [_bits_hex([r[k] for r in results], size) for k in range(3)]

    def _ow_access(self, args: list[str]) -> list[str]:
        """Per access ``HEX:R``: a reset pulse (OW_RESET's rules), write HEX, read R bytes;
        answered ``P:HEX`` each (presence 1/0, the bytes read). Arguments are checked
        before anything reaches the bus."""
        if not self.config.access:
            raise _Refused(ErrorCode.BAD_COMMAND, "unknown command OW_ACCESS")
        index = self._one_wire_bus(args)
        accesses = []
        if not 1 <= len(args) - 1 <= MAX_ACCESSES:
            raise _Refused(ErrorCode.BAD_COMMAND, f"1..{MAX_ACCESSES} accesses")
        for token in args[1:]:
            text, colon, count = token.partition(":")
            try:
                data = bytes.fromhex(text) if colon and not text.count(" ") else None
            except ValueError:
                data = None
            one_digit = len(count) == 1 and "0" <= count <= str(MAX_ACCESS_READ)
            if data is None or not one_digit or len(data) > MAX_ACCESS_WRITE:
                raise _Refused(ErrorCode.BAD_COMMAND, ACCESS_FORM)
            accesses.append((data, int(count)))
        # the time first, in one step (the bus is unpowered, nothing else moves), then the
        # traffic: the first reset pays what OW_RESET would (initialisation, resync)
        spent = self._reset_ms(index) + (len(accesses) - 1) * self.config.byte_ms
        self._spend(spent + sum(len(d) + r for d, r in accesses) * self.config.byte_ms)
        self._reset_done(index)
        out = []
        master = self.masters[index]
        transaction = getattr(master, "transaction", None)
        for data, reads in accesses:
            if transaction is not None:
                presence, answer = transaction(data, reads)
            else:
                presence = master.reset()
                if data:
                    master.write(data)
                answer = master.read(reads) if reads else b""
            out.append(f"{int(presence)}:{answer.hex().upper()}")
        return out

    def _bus(self, args: list[str]) -> list[str]:
        mode = args[0] if args else ""
        if mode == "DATA":
            self._spend(self.config.switch_ms)
            self._all_off()
            return []
        if mode != "POWER" or len(args) != 3:
            raise _Refused(ErrorCode.BAD_COMMAND, "BUS DATA or BUS POWER POLS MAX_MS")
        if len(args[1]) != len(self.buses):
            raise _Refused(ErrorCode.BAD_COMMAND, f"one of P or - per bus ({len(self.buses)})")
        try:
            powered = [Polarity(c) is Polarity.POWER for c in args[1]]
        except ValueError:
            raise _Refused(ErrorCode.BAD_COMMAND, "each bus is P (power) or - (data)") from None
        limit = self._float(args, 2, 0, math.inf)
        if limit > self.config.profile.max_power_on_ms:
            raise _Refused(ErrorCode.POWER_LIMIT, f"max_ms={self.config.profile.max_power_on_ms:g}")
        self._spend(self.config.switch_ms)
        self.bus_mode = BusMode.POWER
        self.spool.set_power(powered)
        self.power_ms, self.power_limit_ms = 0.0, limit
        return []

    def _current(self, args: list[str]) -> list[str]:
        self._spend(self.config.current_sample_ms)
        return [f"{ma:.0f}" for ma in self.spool.current_ma()]

    def _wait(self, args: list[str]) -> list[str]:
        self._spend(self._float(args, 0, 0, MAX_WAIT_MS))
        return []

    def _encoder(self, args: list[str]) -> list[str]:
        return [str(self.reported_encoder())]

    def _stop(self, args: list[str]) -> list[str]:
        self._all_off()
        return []

    def _motor(self, args: list[str]) -> list[str]:
        mode = args[0] if args else ""
        if mode == "FOLD" and len(args) == 4:
            target = self._int(args, 1, 0, 10**9)
            timeout = self._float(args, 2, 1, MAX_WAIT_MS)
            duty = self._float(args, 3, 0.01, 100)
            return self._motor_fold(target, timeout, duty / 100.0)
        if mode == "RELEASE" and len(args) == 2:
            return self._motor_release(self._float(args, 1, 1, MAX_WAIT_MS))
        raise _Refused(
            ErrorCode.BAD_COMMAND, "MOTOR FOLD TARGET TIMEOUT_MS DUTY | RELEASE TIMEOUT_MS"
        )

    def _motor_fold(self, target: int, timeout: float, duty: float) -> list[str]:
        """Wind at ``duty`` (0..1) until the encoder reaches ``target``; stall and timeout
        stops."""
        spool = self.spool
        rate = spool.rate * duty
        elapsed = stalled = 0.0
        self._set_motor(MotorMode.FOLD, duty)  # a new winding run: its encoder slip
        self._publish()
        try:
            while spool.encoder < target - EPS:
                if elapsed >= timeout - EPS:
                    raise _Refused(ErrorCode.TIMEOUT, f"enc={self.reported_encoder()}")
                if stalled >= self.config.stall_ms - EPS:
                    raise _Refused(ErrorCode.STALL, f"enc={self.reported_encoder()}")
                need = (target - spool.encoder + spool.slip_left) / rate
                dt = max(min(MAX_STEP_MS, timeout - elapsed, need), 1e-6)
                before = spool.thread
                self._tick(dt)
                elapsed += dt
                stalled = 0.0 if spool.thread > before + EPS else stalled + dt
        finally:
            self._set_motor(MotorMode.OFF)
        return [f"enc={self.reported_encoder()}"]

    def _motor_release(self, timeout: float) -> list[str]:
        """Unwind at the unfolding speed until every thread is out (the end stop)."""
        spool = self.spool
        elapsed = 0.0
        self._set_motor(MotorMode.RELEASE, 1.0)
        self._publish()
        try:
            while not spool.end_stop:
                if elapsed >= timeout - EPS:
                    raise _Refused(ErrorCode.TIMEOUT, f"enc={self.reported_encoder()}")
                dt = max(
                    min(MAX_STEP_MS, timeout - elapsed, spool.thread / spool.unwind_rate), 1e-6
                )
                self._tick(dt)
                elapsed += dt
            spool.zero_encoder()  # at the end stop the encoder is zeroed
        finally:
            self._set_motor(MotorMode.OFF)
        return ["enc=0"]
