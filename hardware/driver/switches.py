"""The host's record of every DS2413 latch, and which writes a configuration needs.

A latch is ``ds2413.Latch(upper, lower)``: True = that node is HIGH = its PIO latch is
0; ``Latch()`` is the power-up state, idle (every node LOW, no strap heats;
docs/hardware.md "The strap circuit"). The host cannot see the half-bridges, so it
remembers what it wrote (each write is confirmed by the switch's status byte). A rung
whose latch is unknown (after a failed write or a power phase that drew the wrong
current) is always written. Switch writes are the k of the paper's T(N, k): each is a
reset pulse, Match ROM and a PIO Access Write.

``clear_bus`` sets every rung of a bus to idle in one Skip-ROM write. That is the one
broadcast the host uses, and it is safe: idle feeds no strap, so whatever the rungs
held before (a previous session's latches, a reset rung), the broadcast can only
cancel folds, never start one. Wherever a bus's latches are unknown (after discovery:
the DS2413s keep their latches while the bus powers them, so the power-up state cannot
be assumed; after a fault) it makes them known in one write instead of one per rung.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence, Set

from chainfold.hardware import ds2413
from chainfold.hardware.driver.onewire import OneWireMaster, write_latches
from chainfold.hardware.ds2413 import Latch
from chainfold.hardware.rom import RomId
from chainfold.planner.mechanics.bridges import plan_latches, wanted_sides

__all__ = ["SwitchBank", "fold_latches"]


class SwitchBank:
    """Known latches of every switch on every bus; writes through a 1-Wire master.

    ``known[rom]``: the latch the switch confirmed, None while unknown. ``unsettled``:
    the switches not known to be idle (unknown, or a node HIGH), so a configuration
    that is idle almost everywhere is compared on those and its own HIGH nodes only.
    """

    def __init__(self) -> None:
        self.known: dict[RomId, Latch | None] = {}
        self.unsettled: set[RomId] = set()
        # rung orders (a bus's) whose every rung is known -> (order, its unsettled rungs)
        self._covered: dict[int, tuple[Mapping, set[RomId]]] = {}
        self._local: dict[RomId, set[RomId]] = {}  # rung -> its order's unsettled set
        self.writes = 0  # switch writes since construction

    def _record(self, rom: RomId, latch: Latch | None) -> None:
        self.known[rom] = latch
        local = self._local.get(rom)
        if latch == ds2413.OFF:
            self.unsettled.discard(rom)
            if local is not None:
                local.discard(rom)
        else:
            self.unsettled.add(rom)
            if local is not None:
                local.add(rom)

    def forget(self, roms: Sequence[RomId]) -> None:
        """The latches of ``roms`` are unknown from now on (the next plan writes them)."""
        for rom in roms:
            self._record(rom, None)

    def clear_bus(self, master: OneWireMaster, roms: Sequence[RomId]) -> None:
        """Every switch of one bus (``roms``) to idle in one Skip-ROM write (safe: see the
        module docstring)."""
        self.forget(roms)
        for _ in write_latches(master, [(None, ds2413.OFF)]):
            self.writes += 1
        for rom in roms:
            self._record(rom, ds2413.OFF)

    def write(self, master: OneWireMaster, rom: RomId, latch: Latch) -> None:
        """One switch to ``latch`` (Match ROM); known once the switch confirms it."""
        self.write_many(master, {rom: latch})

    def write_many(
        self, master: OneWireMaster, writes: Mapping[RomId, Latch], resync: bool = False
    ) -> None:
        """Switches to their latches in order (``onewire.write_latches``; ``resync``: a bare
        reset first); each is known once it confirms, unknown until then or after a fault."""
        for rom in writes:
            self._record(rom, None)  # unknown until the switch confirms
        for rom, latch in write_latches(master, list(writes.items()), resync):
            self._record(rom, latch)
            self.writes += 1

    def changes(self, desired: dict[RomId, Latch]) -> list[RomId]:
        """Switches whose known latch differs from ``desired`` (or is unknown)."""
        return [rom for rom, latch in desired.items() if self.known.get(rom) != latch]

    def changes_from_idle(
        self, order: Mapping[RomId, int], upper: Set[RomId], lower: Set[RomId]
    ) -> list[tuple[RomId, Latch]]:
        """``changes`` of the configuration that sets the nodes ``upper`` / ``lower`` of the
        rungs ``order`` (rung -> its index) HIGH and every other one LOW, in rung order:
        looks only at those rungs and the unsettled ones, not at every rung."""
        covered = self._covered.get(id(order))
        if covered is None or covered[0] is not order:
            missing = order.keys() - self.known.keys()  # a rung never seen is unknown
            rungs = (upper | lower | self.unsettled) & order.keys() | missing
            if not missing:  # every rung seen (known ones stay known): its own unsettled set
                local = self.unsettled & order.keys()
                self._covered[id(order)] = (order, local)
                for rom in order:
                    self._local[rom] = local
        else:
            rungs = (upper | lower) & order.keys() | covered[1]
        out = []
        for rom in sorted(rungs, key=order.__getitem__):
            latch = Latch(upper=rom in upper, lower=rom in lower)
            if self.known.get(rom) != latch:
                out.append((rom, latch))
        return out


def fold_latches(
    order: Sequence[RomId], folds: Mapping[int, str], known: Mapping[RomId, Latch | None]
) -> dict[RomId, Latch]:
    """The writes (rung -> latch, top first) after which a power phase heats exactly the
    straps of ``folds``.

    ``order`` is the chain's rungs top to bottom; particle p hangs between rung p and
    rung p + 1; ``folds`` maps the folding particles to their side 'L'/'R'. Each folder's
    feeding node is HIGH (rung p's lower for 'L', rung p+1's upper for 'R'), every other
    node LOW; a rung is written iff that differs from ``known`` (absent or None: unknown,
    written). ``planner.mechanics.bridges.plan_latches`` decides (the fold-time model
    counts the same writes).
    """
    if not order:
        if folds:
            raise ValueError("a chain without rungs has no particle to fold")
        return {}
    latches = [known.get(rom) for rom in order]
    plan = plan_latches(
        wanted_sides(len(order) - 1, folds),
        [None if k is None else (k.upper, k.lower) for k in latches],
    )
    return {order[i]: Latch(*latch) for i, latch in sorted(plan.writes.items())}
