"""What every driver operation works with: the link, the switches, the constants, the knowledge."""

from __future__ import annotations

from dataclasses import dataclass, field

from chainfold.hardware.driver.client import Controller, DeviceInfo, LinkMaster
from chainfold.hardware.driver.link import Link
from chainfold.hardware.driver.switches import SwitchBank
from chainfold.hardware.rom import RomId
from chainfold.hardware.settings import DriverSettings
from chainfold.planner.mechanics.profile import HardwareProfile

__all__ = ["Calibration", "ChainKnowledge", "Rig"]


@dataclass(frozen=True)
class Calibration:
    """Measured constants that replace the profile's: counts per particle, t_SMA."""

    counts_per_particle: float
    t_sma_ms: float
    t_sma_min_ms: float | None = None

    @property
    def measured(self) -> bool:
        """True when calibrate() measured these on the display (it records t_sma_min_ms)."""
        return self.t_sma_min_ms is not None


@dataclass
class ChainKnowledge:
    """What the host knows about one chain (bus): its rungs and its particles' states.

    ``rungs`` are top to bottom once ``localized``, in search order before. The
    particles carry no sensors: a state is what was commanded and confirmed by
    the encoder count.
    """

    rungs: list[RomId]
    localized: bool = False
    states: list[str] = field(default_factory=list)

    @property
    def particles(self) -> int:
        return max(len(self.rungs) - 1, 0)

    @property
    def index(self) -> dict[RomId, int]:
        """Rung -> its position in ``rungs`` (kept while ``rungs`` is the same list)."""
        cached = self.__dict__.get("_index")
        if cached is None or cached[0] is not self.rungs or len(cached[1]) != len(self.rungs):
            cached = (self.rungs, {rom: i for i, rom in enumerate(self.rungs)})
            self.__dict__["_index"] = cached
        return cached[1]


@dataclass
class Rig:
    """A connected display: link and controller, switches, constants and knowledge."""

    link: Link
    controller: Controller
    info: DeviceInfo
    profile: HardwareProfile
    settings: DriverSettings
    calibration: Calibration
    bank: SwitchBank = field(default_factory=SwitchBank)
    chains: list[ChainKnowledge] = field(default_factory=list)
    thread_counts: float = 0.0  # thread wound since the last release, counts (estimate)
    encoder: int = 0
    counts_in_use: float | None = None  # counts per particle of the last fold operation
    # bus -> mA one strap drew in this session's last run that passed the current check
    strap_ma: dict[int, float] = field(default_factory=dict)

    def counts_per_particle(self, edge_length: float | None = None) -> float:
        """Encoder counts one particle takes: as calibrated, else the profile's for the
        plan's edge (a particle takes up one edge of thread, docs/mechanics.md)."""
        if self.calibration.measured or edge_length is None:
            return self.calibration.counts_per_particle
        return self.profile.counts_for_edge(edge_length)

    @property
    def buses(self) -> int:
        return self.info.buses

    def master(self, bus: int) -> LinkMaster:
        return LinkMaster(self.link, bus, self.info.offers_access)
