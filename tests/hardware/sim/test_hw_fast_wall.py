"""The bundled virtual chain discovers and localizes the app's default display in seconds.

The default display (24 chains of 160 particles) on the virtual chain the app and
``chainfold device`` open by default (``virtual_chain_url``, speed max): discover and
localize in seconds, the order right by the simulator's own ground truth, and the real
display's time (the device clock) still counted: over an hour.

The target, 10 s, is the benchmark's (``python3 dev.py bench localize`` times the fast path
against the old one in the same run: 7.9 s of CPU on a quiet machine of this kind). This
test guards against losing the fast path (the old one took minutes) with twice the target,
of this process's CPU and, when a core is free, of wall time: a shared machine stretched one
CI run's CPU time to 13.9 s.
"""

from __future__ import annotations

import os
import time

import pytest

from chainfold.hardware.driver.ports import virtual_chain_url
from chainfold.hardware.driver.session import DeviceSession
from chainfold.planner.plan_model import DisplaySettings

#: Twice the 10 s target (module docstring).
LIMIT_S = 20.0


@pytest.mark.slow
def test_the_default_display_discovers_and_localizes_in_seconds():
    display = DisplaySettings()
    url = virtual_chain_url(display.chains, display.particles_per_chain)
    with DeviceSession(url) as session:
        start_wall, start_cpu = time.monotonic(), time.process_time()
        start_ms = session.rig.controller.time_ms()
        session.discover()
        report = session.localize(force=True)
        wall, cpu = time.monotonic() - start_wall, time.process_time() - start_cpu
        device_ms = session.rig.controller.time_ms() - start_ms
        truth = [c["roms"] for c in session.rig.link.port.controller.snapshot()["chains"]]
        assert session.chains() == truth
    assert (display.chains, display.particles_per_chain) == (24, 160)
    assert report.probes > 5000 and device_ms > 3600_000  # the real display: over an hour
    assert cpu < LIMIT_S, f"{cpu:.1f} s of CPU ({wall:.1f} s wall)"
    if os.getloadavg()[0] < (os.cpu_count() or 1) - 0.5:  # a core is free
        assert wall < LIMIT_S, f"{wall:.1f} s wall ({cpu:.1f} s of CPU)"
