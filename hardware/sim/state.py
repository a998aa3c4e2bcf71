"""The virtual chain's state file: the ground truth, rewritten atomically on every change.

Its content (docs/hardware.md "The virtual chain's state file"), built by ``snapshot``
for the Python controller and the firmware co-simulation alike: ``protocol`` (3),
per chain its ``roms`` top to bottom, ``particles`` ('S', 'L', 'R'), ``heat_peak`` (each
particle's highest strap heat fraction since start, 1.0 = unlocks, 3 decimals), and
``motor``, ``bus``, ``sim_time_ms``, ``encoder``, ``silent``.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from chainfold.hardware.protocol import PROTOCOL_VERSION, BusMode, MotorMode
from chainfold.planner.files.plumbing import RewrittenFile, read_json

__all__ = ["StateFileWriter", "read_state", "snapshot"]


def snapshot(
    chains,
    *,
    motor: MotorMode,
    bus: BusMode,
    sim_time_ms: float,
    encoder: int,
    silent: bool,
) -> dict:
    """The state-file content of ``chains`` (hardware/sim/chain.py ``SimChain``s)."""
    return {
        "protocol": PROTOCOL_VERSION,
        "chains": [
            {
                "roms": [n.rom.hex() for n in c.nodes],
                "particles": list(c.states),
                "heat_peak": [round(float(h), 3) for h in c.heat_peak],
            }
            for c in chains
        ],
        "motor": motor.value,
        "bus": bus.value,
        "sim_time_ms": round(sim_time_ms, 3),
        "encoder": encoder,
        "silent": silent,
    }


class StateFileWriter:
    """Writes a snapshot to ``path`` whole (planner.files.plumbing.RewrittenFile: a reader
    never sees half a file); an unchanged snapshot is not rewritten. A localization
    rewrites the file after every command (41,000 times for a pairwise search at N = 160),
    so the text is one compact ``json.dumps`` (the C encoder: an indent takes the
    pure-Python one, 4x slower)."""

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)
        self._file = RewrittenFile(self.path)
        self._last: str | None = None

    def __call__(self, snapshot: dict) -> None:
        text = json.dumps(snapshot)
        if text == self._last:
            return
        self._file.write(text)
        self._last = text


def read_state(path: str | os.PathLike) -> dict:
    """A state file written by StateFileWriter."""
    return read_json(path, "virtual chain state file")
