"""Serving the virtual chain on a pseudo-terminal (``chainfold virtual-chain``)."""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import TextIO

from chainfold.hardware.sim.config import SimConfig
from chainfold.hardware.sim.device import VirtualController
from chainfold.hardware.sim.ports import FdPort, raw_pty_until_signal
from chainfold.hardware.sim.serving import Server
from chainfold.hardware.sim.state import StateFileWriter

__all__ = ["Server", "serve_on_pty", "serve_pty"]


def serve_on_pty(
    make: Callable[[FdPort, Callable[[dict], None] | None], Server],
    state_file: str | None,
    out: TextIO = sys.stdout,
) -> None:
    """Open a raw pty, build the server with ``make(port, on_change)``, print the pty's
    path as the first line of ``out`` and serve until SIGTERM/SIGINT.

    The pty is raw (no echo, no newline translation), so a host opens its path like
    any serial port; hosts may come and go (a closed host side is a hang-up, not the
    end). ``on_change`` writes the state file (None without one).
    """
    writer = StateFileWriter(state_file) if state_file else None
    with raw_pty_until_signal() as pty:
        server = make(FdPort(pty.master), writer)
        print(pty.path, file=out, flush=True)
        server.serve(pty.stop.is_set)


def serve_pty(config: SimConfig, state_file: str | None, out: TextIO = sys.stdout) -> None:
    """The Python virtual controller on a pty (``serve_on_pty``)."""
    serve_on_pty(lambda port, writer: VirtualController(config, port, writer), state_file, out)
