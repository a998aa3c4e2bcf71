"""A localization probe whose power the device cut before the current was read is taken again.

On a noisy line the resends of BUS POWER and CURRENT can outlast the probe's power-on window;
the firmware then ends the power on its own, and the current it reports means nothing.
"""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from chainfold.hardware.driver.localize import Probe
from chainfold.hardware.driver.operations import _probe
from chainfold.hardware.driver.rig import ChainKnowledge
from chainfold.hardware.driver.switches import SwitchBank
from chainfold.hardware.errors import DeviceFault
from chainfold.hardware.protocol import BusMode
from chainfold.hardware.settings import DriverSettings
from chainfold.planner.mechanics.profile import HardwareProfile


class Controller:
    """Powers for ``window`` ms; the reading takes ``read_ms``: the power is off by then if
    the window was shorter."""

    def __init__(self, read_ms: float) -> None:
        self.read_ms = read_ms
        self.windows: list[float] = []
        self.clock_ms = 0.0

    def time_ms(self) -> float:
        return self.clock_ms

    def bus_power(self, polarity, window_ms: float) -> None:
        self.windows.append(window_ms)
        self.clock_ms += self.read_ms  # the phase lasts the reading

    def current_ma(self) -> list[float]:
        return [240.0 if self.windows[-1] > self.read_ms else 0.0]

    def status(self):
        on = self.windows[-1] > self.read_ms
        return SimpleNamespace(bus=BusMode.POWER if on else BusMode.DATA)

    def bus_data(self) -> None:
        pass


def _rig(controller: Controller):
    return SimpleNamespace(
        chains=[ChainKnowledge(rungs=[])],
        bank=SwitchBank(),
        buses=1,
        settings=DriverSettings(),
        profile=HardwareProfile(),
        controller=controller,
    )


def test_a_probe_cut_short_is_taken_again_with_a_longer_window():
    controller = Controller(read_ms=120.0)
    assert _probe(_rig(controller), {0: Probe()}) == {0: 240.0}
    assert controller.windows[0] == DriverSettings().probe_power_ms
    assert controller.windows[-1] > 120.0
    assert max(controller.windows) <= HardwareProfile().t_sma_min_ms / 2  # no strap unlocks


def test_a_line_too_slow_for_any_safe_window_is_a_clear_fault():
    controller = Controller(read_ms=10_000.0)
    with pytest.raises(DeviceFault, match="lost its power before its current could be read"):
        _probe(_rig(controller), {0: Probe()})
    assert max(controller.windows) == pytest.approx(HardwareProfile().t_sma_min_ms / 2)


class LimitDuringRead(Controller):
    """The limit strikes while the device samples: CURRENT itself ends in ERR POWER_LIMIT
    (what the firmware answered at 5 % corrupt bytes, N = 30, before this was handled)."""

    def current_ma(self) -> list[float]:
        if self.windows[-1] <= self.read_ms:
            raise DeviceFault("device refused CURRENT: POWER_LIMIT (on_ms=51)", "POWER_LIMIT")
        return super().current_ma()


def test_a_power_limit_during_the_current_reading_is_a_cut_probe_taken_again():
    controller = LimitDuringRead(read_ms=120.0)
    assert _probe(_rig(controller), {0: Probe()}) == {0: 240.0}
    assert len(controller.windows) > 1 and controller.windows[-1] > 120.0


def test_other_faults_of_the_current_reading_are_not_swallowed():
    class Broken(Controller):
        def current_ma(self) -> list[float]:
            raise DeviceFault("device refused CURRENT: BAD_COMMAND", "BAD_COMMAND")

    with pytest.raises(DeviceFault, match="BAD_COMMAND"):
        _probe(_rig(Broken(read_ms=0.0)), {0: Probe()})
