"""Serving a simulated chain's bus as an emulated DS2480B adapter on a pty.

``chainfold virtual-chain --onewire-adapter ds2480b`` offers bus 0 of the
virtual display the way a DS9097U-style USB adapter offers a real 1-Wire bus, so
1-Wire software written by others (OWFS's owserver) can look at it. The chain is
built exactly as the virtual controller builds it (same seed, same ROMs); the
state file adds every rung's two PIO latches (1 = transistor off, the power-up
state; docs/hardware.md).
"""

from __future__ import annotations

import fcntl
import struct
import sys
import termios
from typing import TextIO

from chainfold.hardware.sim.config import SimConfig
from chainfold.hardware.sim.device import VirtualController
from chainfold.hardware.sim.ds2480b import Ds2480b
from chainfold.hardware.sim.ports import FdPort
from chainfold.hardware.sim.server import serve_on_pty
from chainfold.hardware.sim.serving import serve_loop

__all__ = ["AdapterServer", "serve_ds2480b_pty", "adapter_snapshot"]

#: TIOCPKT control bit: the other side flushed the data it wrote (tty_ioctl(4)).
TIOCPKT_FLUSHWRITE = 0x02


def adapter_snapshot(controller: VirtualController) -> dict:
    """The virtual controller's snapshot plus each rung's latches ``[PIOA, PIOB]``."""
    snapshot = controller.snapshot()
    for chain, entry in zip(controller.chains, snapshot["chains"], strict=True):
        entry["latches"] = [[n.pioa_latch, n.piob_latch] for n in chain.nodes]
    return snapshot


class AdapterServer:
    """Bus 0 of the virtual display behind an emulated DS2480B on ``port`` (a pty master)."""

    def __init__(self, config: SimConfig, port: FdPort, on_change=None) -> None:
        self.controller = VirtualController(config, port=port)
        self.chip = Ds2480b(self.controller.buses[0])
        self.port = port
        self.on_change = on_change
        # packet mode: every read says whether it carries data or the host flushed
        fcntl.ioctl(port.fd, termios.TIOCPKT, struct.pack("i", 1))

    def _publish(self) -> None:
        if self.on_change:
            self.on_change(adapter_snapshot(self.controller))

    def serve(self, stop) -> None:
        """Answer the host's bytes until ``stop()`` (``serve_loop``)."""
        serve_loop(stop, self._turn, self._publish, self._publish)

    def _turn(self) -> None:
        """One packet from the host: a flush, or bytes the chip answers."""
        packet = self.port.read(0.05)
        if not packet:
            return
        if packet[0] != 0:  # a control packet
            if packet[0] & TIOCPKT_FLUSHWRITE:
                self.chip.host_flushed()
            return
        answer = self.chip.feed(packet[1:])
        if answer:
            self.port.write(answer)
        self._publish()


def serve_ds2480b_pty(config: SimConfig, state_file: str | None, out: TextIO = sys.stdout) -> None:
    """Open a raw pty, print its path on the first line of ``out``, serve until SIGTERM/SIGINT."""
    if config.chains != 1:
        from chainfold.planner.errors import InputError

        raise InputError("--onewire-adapter ds2480b serves one bus: use --chains 1")
    serve_on_pty(lambda port, writer: AdapterServer(config, port, writer), state_file, out)
