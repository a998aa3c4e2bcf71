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
import stat
from pathlib import Path

from chainfold.hardware.protocol import PROTOCOL_VERSION, BusMode, MotorMode
from chainfold.planner.errors import InputError
from chainfold.planner.files.plumbing import read_json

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
    """Writes a snapshot to ``path`` through a temporary file and ``os.replace``.

    A reader never sees a half-written file; an unchanged snapshot is not rewritten. The
    target is what ``plumbing.write_text`` would write (docs/limits.md "Files"): a symbolic
    link is followed and its target replaced, an existing file keeps its permissions, a
    FIFO or a device is written in place. A localization rewrites the file after every
    command (41,000 times for a pairwise search at N = 160), so that target is found once,
    not per write, and a write is one compact ``json.dumps`` (the C encoder: an indent takes
    the pure-Python one, 4x slower), one open, one write and one rename of a temporary name
    of this writer's own: about half the time of ``write_text`` (160 particles on an ext4
    disk: 0.3 ms against 0.64 ms).
    """

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)
        self._target = Path(os.path.realpath(self.path))
        self._in_place = self._target.exists() and not self._target.is_file()
        self._mode = stat.S_IMODE(self._target.stat().st_mode) if self._target.is_file() else None
        self._tmp = self._target.with_name(f".{self._target.name}.{os.getpid()}.{id(self)}.tmp")
        self._last: str | None = None

    def __call__(self, snapshot: dict) -> None:
        text = json.dumps(snapshot)
        if text == self._last:
            return
        try:
            if self._in_place:
                with open(self._target, "w", encoding="utf-8") as handle:
                    handle.write(text)
            else:
                with open(self._tmp, "w", encoding="utf-8") as handle:
                    if self._mode is not None:
                        os.fchmod(handle.fileno(), self._mode)
                    handle.write(text)
                os.replace(self._tmp, self._target)
        except OSError as error:
            self._tmp.unlink(missing_ok=True)
            raise InputError(f"{self.path}: cannot write: {error.strerror or error}") from None
        self._last = text


def read_state(path: str | os.PathLike) -> dict:
    """A state file written by StateFileWriter."""
    return read_json(path, "virtual chain state file")
