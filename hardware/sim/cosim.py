"""The controller firmware in simavr against the virtual chain (``virtual-chain --firmware``).

The co-simulation harness (hardware/firmware/cosim/cosim.c, built next to the
firmware as ``build/cosim``) runs the real firmware binary on simavr's
ATmega2560 and stops after every slice of simulated time; this module is the
rest of the world in the same lockstep: the host's bytes from the pty onto
UART0 (with the line-noise faults), three emulated DS2482-800s on the TWI
(hardware/sim/ds2482.py, addresses 0x18..0x1A; chain j on chip j // 8, channel
j % 8) in front of the chains' simulated 1-Wire buses, answering each I²C event
within the slice, the commutator's 48 outputs (six 74HC595s, modelled in the
harness; bit 2j bus j's power switch, 2j+1 its data-line disconnect) onto the
buses' power (``Spool.step``: the chains' straps heat from their own latches, and
a ``reset-rung`` fault strikes as each power phase starts, as on the Python
controller), the motor PWM and direction onto the spool, the encoder position and
end-stop switch back onto the pins, and every bus's current-sense voltage
(``Spool.current_ma``, the one current model of both controllers) to the harness,
whose model of the two 16:1 muxes puts the selected buses' voltages on ADC0 and
ADC1 as the firmware switches them (docs/hardware.md "The firmware in simavr").
The harness also counts the commutator's break-before-make violations; the state
file reports them as ``commutator_overlaps``.

Time: while a command runs (the activity LED is lit), the motor turns or host
bytes are in flight, simulated time is paced at ``speed`` (``max``: as fast as
simavr runs). While idle the simulation first waits for the host (up to
HOST_GRACE_S after its last bytes) without letting device time pass: the host's
latency costs no device time, as with the Python controller. After that, idle
time passes at most at real time, so the firmware's power-on limit counts real
seconds of a quiet host. The firmware's host-loss rule (protocol 3: no host byte
for 1000 ms while power or motor is on) counts its own clock; so that it counts
real time at any ``speed``, simulated time while power or motor is on runs at most
QUIET_LEAD_S ahead of the real time since the host's last byte (a live host's
keep-alives, every 0.5 s, reset both): a silent host loses power and motor after
0.75 s (a command running) to 1.25 s (idle: the grace) of real time. The fault
``silent-after:MS`` hangs the controller at that simulated time: the link goes dead
and the MCU is reset as its watchdog would, so motor and power fall off.
"""

from __future__ import annotations

import math
import os
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from chainfold.hardware.protocol import BusMode
from chainfold.hardware.sim.bus import SimBus
from chainfold.hardware.sim.config import SimConfig
from chainfold.hardware.sim.device import build_world
from chainfold.hardware.sim.ds2482 import Ds2482
from chainfold.hardware.sim.faults import NoisyChannel
from chainfold.hardware.sim.i2c import I2cBus
from chainfold.hardware.sim.ports import FdPort, raw_pty_until_signal
from chainfold.hardware.sim.serving import serve_loop
from chainfold.hardware.sim.spool import Spool
from chainfold.hardware.sim.state import snapshot
from chainfold.planner.errors import InputError

__all__ = ["FirmwareBridge", "harness_for", "MAX_FIRMWARE_BUSES", "BUILD_HINT", "ds2482_chips"]

#: Buses the firmware serves (board.h MAX_BUSES): its three DS2482-800s' 24 channels,
#: with two commutator outputs and one current-sense mux channel each.
MAX_FIRMWARE_BUSES = 24
#: The DS2482-800s on the board (board.h): 7-bit addresses from DS2482_ADDRESS on.
DS2482_ADDRESS = 0x18
DS2482_COUNT = 3
DS2482_CHANNELS = 8
BUILD_HINT = "build it with: make -C hardware/firmware"
#: Simulated µs per slice while busy / idle.
BUSY_SLICE_US = 1000
IDLE_SLICE_US = 5000
#: Real seconds the simulation waits for a host that spoke last, before device time
#: passes again while idle: longer than the host's reply timeout (0.2 s), so a resend
#: after a lost frame costs no device time either.
HOST_GRACE_S = 0.25
#: Simulated µs a host byte may take to reach the firmware (115200 baud: 87 µs a byte,
#: simavr's UART a little more), and the margin after the last one: while host bytes
#: may still be in flight the simulation runs on instead of waiting for the host.
HOST_BYTE_US = 120
HOST_MARGIN_US = 2000
#: A read answer that holds until the next I²C event (ns, fits the harness's 64 bits).
HOLD_FOREVER_NS = 2**62
#: Real seconds simulated time may run ahead of the real time since the host's last
#: byte while power or motor is on: the firmware's 1000 ms quiet rule then strikes
#: after 0.75 s (a command running) to 1.25 s (idle, behind HOST_GRACE_S) of real
#: silence, never within the host's 0.5 s keep-alive period.
QUIET_LEAD_S = 0.25
#: ADC input per mA of bus current (docs/hardware.md: 0.1 ohm shunt, gain 20).
MV_PER_MA = 2.0
ADC_MAX_MV = 5000


def harness_for(elf: str | os.PathLike) -> Path:
    """The harness binary beside ``elf``; InputError naming what is missing."""
    path = Path(elf)
    if not path.is_file():
        raise InputError(f"no firmware ELF at {path} ({BUILD_HINT})")
    harness = path.parent / "cosim"
    if not os.access(harness, os.X_OK):
        raise InputError(f"no co-simulation harness {harness} ({BUILD_HINT})")
    return harness


def _hex(data: bytes) -> str:
    return data.hex().upper() if data else "-"


def ds2482_chips(buses: list[SimBus]) -> I2cBus:
    """The board's DS2482-800s with ``buses`` on their channels, in order (bus j on
    chip j // 8, channel j % 8); the other channels have nothing wired."""
    chips = {}
    for i in range(DS2482_COUNT):
        wired = buses[i * DS2482_CHANNELS : (i + 1) * DS2482_CHANNELS]
        channels = wired + [SimBus([]) for _ in range(DS2482_CHANNELS - len(wired))]
        chips[DS2482_ADDRESS + i] = Ds2482(channels)
    return I2cBus(chips)


class FirmwareBridge:
    """One co-simulation: the harness process and the world behind the firmware's pins."""

    def __init__(
        self,
        config: SimConfig,
        elf: str | os.PathLike,
        port: FdPort,
        on_change: Callable[[dict], None] | None = None,
    ) -> None:
        if config.chains > MAX_FIRMWARE_BUSES:
            raise InputError(
                f"the firmware serves at most {MAX_FIRMWARE_BUSES} buses (its 1-Wire masters' "
                f"channels), asked for {config.chains} chains"
            )
        harness = harness_for(elf)
        self.config = config
        self.port = port
        self.on_change = on_change
        # the same ROMs, wiring order and chains as the Python controller for this seed
        self.chains, buses = build_world(config)
        self.twi = ds2482_chips(buses)
        self.spool = Spool(config, self.chains)
        noise_rng = np.random.default_rng([config.seed, 1])
        faults = config.faults
        self._host_noise = NoisyChannel(noise_rng, faults.corrupt_rate, faults.drop_rate)
        self._device_noise = NoisyChannel(noise_rng, faults.corrupt_rate, faults.drop_rate)
        self.silent = False
        self.t_us = 0
        self._reset_pending = False
        self._input_due_us = 0
        self._anchor: tuple[int, float, bool] | None = None
        self._host_seen = -math.inf  # real time of the host's last bytes
        self._host_sim_us = 0  # simulated time they reached the firmware
        self.overlaps = 0  # the harness's break-before-make count
        self._mid_frame = False
        self.mux_select = 0
        log = os.environ.get("CHAINFOLD_COSIM_LOG")
        self._log = open(log, "ab") if log else None  # noqa: SIM115 - lives as long as the bridge
        self.process = subprocess.Popen(
            [str(harness), str(elf)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=self._log or subprocess.DEVNULL,
        )

    # -- ground truth ---------------------------------------------------------------------
    def snapshot(self) -> dict:
        """The state file of docs/hardware.md (hardware/sim/state.py ``snapshot``), from
        the pins and the mechanics, with the harness's ``commutator_overlaps``."""
        return snapshot(
            self.chains,
            motor=self.spool.motor,
            bus=self.spool.bus,
            sim_time_ms=self.t_us / 1000.0,
            encoder=math.floor(self.spool.encoder + 1e-9),
            silent=self.silent,
        ) | {"commutator_overlaps": self.overlaps}

    def _publish(self) -> None:
        if self.on_change is not None:
            self.on_change(self.snapshot())

    # -- the lockstep loop ----------------------------------------------------------------
    def serve(self, stop: Callable[[], bool]) -> None:
        """Run slices until ``stop()``; the harness is gone and the state final afterwards
        (``serve_loop``)."""
        serve_loop(stop, self.step, self._publish, self.close)

    def close(self) -> None:
        """End the harness: the board loses power, motor and commutator fall off."""
        if self.process.poll() is None:
            self.process.kill()
        self.process.wait()
        for stream in (self.process.stdin, self.process.stdout):
            if stream:
                stream.close()
        self.spool.step(0.0, 0.0, False, 0)
        self._publish()
        if self._log:
            self._log.close()

    def step(self) -> bool:
        """One slice: read the harness's report, move the world, answer. False: it stopped."""
        while True:
            line = self.process.stdout.readline()
            if not line:
                return False
            parts = line.split()
            if len(parts) == 5 and parts[0] == b"I":
                if not self._answer_twi(parts):
                    return False
            elif len(parts) == 9 and parts[0] == b"S":
                break  # other lines are simavr's own notes (the loader's)
        t_us, duty, direction = (int(p) for p in parts[1:4])
        pins = int(parts[4], 16)  # the 48 gate outputs, bit k = output k
        led = int(parts[5])
        self.mux_select = int(parts[6])  # the current-sense muxes' channel at the slice's end
        overlaps = int(parts[7])
        sent = b"" if parts[8] == b"-" else bytes.fromhex(parts[8].decode())
        dt_ms = (t_us - self.t_us) / 1000.0
        changed = self.spool.step(dt_ms, duty / 100000.0, direction == 1, pins)
        self.t_us = t_us
        changed = changed or overlaps != self.overlaps
        self.overlaps = overlaps
        limit = self.config.faults.silent_after_ms
        if limit is not None and not self.silent and t_us >= limit * 1000:
            self.silent = True
            self._reset_pending = True
            changed = True
        if changed or sent or led == 0:
            self._publish()  # before the reply reaches the host, who may read the state next
        if sent and not self.silent:
            self.port.write(self._device_noise(sent))
        if sent:
            self._mid_frame = not sent.endswith(b"\n")  # the rest of a reply follows
        busy = bool(led or duty or self._mid_frame or t_us < self._input_due_us)
        host = self._pace(t_us, busy, bool(duty) or self.spool.bus is BusMode.POWER)
        if host and not self.silent:
            host = self._host_noise(host)
            flight = HOST_BYTE_US * len(host) + HOST_MARGIN_US
            self._input_due_us = max(self._input_due_us, t_us) + flight
        else:
            host = b""
        currents = self.spool.current_ma()
        millivolts = [min(round(ma * MV_PER_MA), ADC_MAX_MV) for ma in currents]
        slice_us = BUSY_SLICE_US if busy or host else IDLE_SLICE_US
        reply = [
            "R",
            str(slice_us),
            str(self.spool.encoder_steps()),
            "1" if self.spool.end_stop else "0",
            "1" if self._reset_pending else "0",
            _hex(host),
            *(str(mv) for mv in millivolts),
        ]
        self._reset_pending = False
        try:
            self.process.stdin.write((" ".join(reply) + "\n").encode())
            self.process.stdin.flush()
        except BrokenPipeError:
            return False
        return True

    def _answer_twi(self, parts: list[bytes]) -> bool:
        """Answer one I²C event of the firmware's TWI master (the harness waits for it)."""
        t_us = int(parts[1]) / 1000.0
        kind = parts[2].decode()
        ack, byte, hold_us = self.twi.event(t_us, kind, int(parts[3], 16), int(parts[4], 16))
        if kind == "P":
            return True  # a STOP is not answered
        hold_ns = 0 if hold_us <= t_us else min(HOLD_FOREVER_NS, hold_us * 1000)
        try:
            self.process.stdin.write(b"A %d %02X %d\n" % (int(ack), byte, int(hold_ns)))
            self.process.stdin.flush()
        except BrokenPipeError:
            return False
        return True

    def _pace(self, t_us: int, busy: bool, guarded: bool) -> bytes:
        """Wait until real time catches up with simulated time; whatever the host sent.

        While idle and the host spoke within HOST_GRACE_S, the simulation waits for
        it without letting device time pass (the host's own latency costs no device
        time, as with the Python controller); a host quiet for longer is seen by the
        device in real time. ``guarded``: power or motor is on, so the firmware
        counts the host's silence: simulated time stays within QUIET_LEAD_S of the
        real time since the host's last byte.
        """
        now = time.monotonic()
        if not busy and now - self._host_seen < HOST_GRACE_S:
            data = self.port.read(HOST_GRACE_S - (now - self._host_seen))
            if data:
                return self._heard(t_us, busy, data)
            now = time.monotonic()
            self._anchor = (t_us, now, busy)  # the grace ends: real time from here
        speed = self.config.speed if busy else min(self.config.speed, 1.0)
        if self._anchor is None or self._anchor[2] != busy:
            self._anchor = (t_us, now, busy)
        wait = 0.0
        if not math.isinf(speed):
            sim_s = (t_us - self._anchor[0]) / 1e6
            wait = max(0.0, self._anchor[1] + sim_s / speed - now)
        if guarded:
            quiet_sim_s = (t_us - self._host_sim_us) / 1e6
            wait = max(wait, self._host_seen + quiet_sim_s - QUIET_LEAD_S - now)
        data = self.port.read(wait)
        return self._heard(t_us, busy, data) if data else data

    def _heard(self, t_us: int, busy: bool, data: bytes) -> bytes:
        """Host bytes arrived now, at simulated ``t_us``: answer the host at once."""
        self._host_seen = time.monotonic()
        self._host_sim_us = t_us
        self._anchor = (t_us, self._host_seen, busy)
        return data


def serve_firmware_pty(
    config: SimConfig, elf: str | os.PathLike, state_file: str | None, out=None
) -> None:
    """Open a raw pty, print its path on the first line, run the co-simulation until
    SIGTERM/SIGINT (or the harness stops); the state file is final afterwards."""
    import sys

    from chainfold.hardware.sim.state import StateFileWriter

    out = out or sys.stdout
    harness_for(elf)
    writer = StateFileWriter(state_file) if state_file else None
    with raw_pty_until_signal() as pty:
        bridge = FirmwareBridge(config, elf, FdPort(pty.master), on_change=writer)
        print(pty.path, file=out, flush=True)
        bridge.serve(pty.stop.is_set)
