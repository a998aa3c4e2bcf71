"""Localization probes paced so that no strap passes a quarter of its unlock heat
(docs/hardware.md "Heat during localization").

A strap conducts in probe after probe of its rung's search and cools only between them,
so its heat depends on how fast the host and the controller turn a probe round: the
faster they are (one ``OW_ACCESS`` frame instead of four commands per switch write), the
less a strap cools. Each node driven HIGH feeds one strap, its particle's L or R (docs/
hardware.md "Truth table"), and only while it is HIGH; so the pacer follows one strap per
node: heated in each power phase its node is HIGH in, for as long as the device clock says
the phase lasted, at the most current the profile allows (planner.mechanics.electrics),
by the lumped heat model (planner.mechanics.thermal). Before a phase it says how long to
wait, unpowered, so that each strap the phase feeds takes it within ``PROBE_HEAT_LIMIT``.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Iterable

from chainfold.planner.mechanics.electrics import strap_current_range_ma
from chainfold.planner.mechanics.profile import HardwareProfile
from chainfold.planner.mechanics.thermal import cooling_wait_ms, steady_heat

__all__ = ["PROBE_HEAT_LIMIT", "ProbePacer"]

#: The heat fraction (1.0 unlocks a strap) no strap may pass during localization.
PROBE_HEAT_LIMIT = 0.25


class ProbePacer:
    """Each node's strap's heat over a localization's power phases, on the device clock.

    >>> pacer = ProbePacer(HardwareProfile())
    >>> pacer.wait_ms(0.0, 5.0, ["a"])  # cold: at once
    0.0
    >>> t = waited = 0.0
    >>> for _ in range(200):  # 5 ms phases 25 ms apart: unpaced, the heat would reach 0.6
    ...     wait = pacer.wait_ms(t, 5.0, ["a"])
    ...     waited, t = waited + wait, t + wait
    ...     pacer.record(t, t + 5.0, ["a"])
    ...     t += 30.0
    >>> pacer.heat_of("a", t) <= PROBE_HEAT_LIMIT and waited > 0
    True
    >>> pacer.wait_ms(t, 5.0, ["b"])  # another node's strap is cold
    0.0
    """

    def __init__(self, profile: HardwareProfile, limit: float = PROBE_HEAT_LIMIT) -> None:
        self.profile = profile
        self.limit = limit
        self.current_ma = strap_current_range_ma(profile)[1]
        # heat_after's step in plain floats (thousands of straps per probe on 24 buses)
        self._h_inf = float(steady_heat(profile, self.current_ma))
        self._tau = profile.strap_tau_ms
        self._straps: dict[Hashable, tuple[float, float]] = {}  # node -> (heat, at ms)
        self.last_on_ms: float | None = None  # the last phase's length: the next one's guess
        self._clock_ms: float | None = None

    def clock_ms(self, controller) -> float:
        """The device time one clock reading takes (measured once): the reading before a
        phase and the one after it bracket the phase by about that much unpowered time."""
        if self._clock_ms is None:
            first = controller.time_ms()
            self._clock_ms = max(controller.time_ms() - first, 0.0)
        return self._clock_ms

    def heat_of(self, node: Hashable, now_ms: float) -> float:
        """The heat of ``node``'s strap at ``now_ms`` (0 for a strap never fed)."""
        heat, at = self._straps.get(node, (0.0, now_ms))
        if heat <= 0.0:
            return 0.0
        return heat * math.exp(-max(now_ms - at, 0.0) / self._tau)  # heat_after, unpowered

    def wait_ms(self, now_ms: float, on_ms: float, nodes: Iterable[Hashable]) -> float:
        """How long to wait from ``now_ms`` before a phase of about ``on_ms`` that drives
        ``nodes`` HIGH; a phase too long for the limit on its own waits until its straps
        are cold (5 tau)."""
        hottest = max((self.heat_of(n, now_ms) for n in nodes), default=0.0)
        wait = cooling_wait_ms(hottest, self.current_ma, on_ms, self.limit, self.profile)
        return 5.0 * self.profile.strap_tau_ms if math.isinf(wait) else wait

    def record(self, start_ms: float, end_ms: float, nodes: Iterable[Hashable]) -> None:
        """A power phase from ``start_ms`` to ``end_ms`` (device clock) drove ``nodes``
        HIGH: their straps heated."""
        on = max(end_ms - start_ms, 0.0)
        decay, h_inf = math.exp(-on / self._tau), self._h_inf
        for node in nodes:
            h = self.heat_of(node, start_ms)
            self._straps[node] = (h_inf + (h - h_inf) * decay, end_ms)  # heat_after, powered
        self.last_on_ms = on
