"""Localization end to end on the Python virtual controller: in process (``chainfoldsim://``)
and over a real pty (``chainfold virtual-chain``; the dead node also through the firmware
in simavr), judged by the simulator's ground truth (its nodes' latches, its state file's
order and heat), never by the driver's report."""

import json

import pytest
from support.firmware import firmware_elf
from support.hw_helpers import device, read_state, virtual_chain

from chainfold.hardware.driver.localize import ChainBroken
from chainfold.hardware.driver.probe_heat import PROBE_HEAT_LIMIT
from chainfold.hardware.driver.session import DeviceSession
from chainfold.planner.mechanics.electrics import strap_current_ma, strap_current_range_ma
from chainfold.planner.mechanics.profile import HardwareProfile


def url(particles, chains=1, seed=7, extra=""):
    return (
        f"chainfoldsim://?chains={chains}&particles={particles}&seed={seed}&speed=max"
        f"&strap-spread=1{extra}"
    )


def controller(session):
    return session.rig.link.port.controller


@pytest.mark.parametrize("method", ["pairwise", "group"])
def test_both_methods_find_the_true_order_and_leave_every_latch_idle(method):
    with DeviceSession(url(12, chains=2)) as session:
        session.discover()
        report = session.localize(method, force=True)
        sim = controller(session)
        truth = [c["roms"] for c in sim.snapshot()["chains"]]
        assert session.chains() == truth
        latches = [(n.pioa_latch, n.piob_latch) for c in sim.chains for n in c.nodes]
        assert set(latches) == {(1, 1)}  # every node LOW: the power-up state
        assert sim.snapshot()["bus"] == "data" and sim.snapshot()["motor"] == "off"
    assert report.probes > 0 and report.switch_writes > 0 and report.time_ms > 0


@pytest.mark.parametrize(("where", "dead"), [("top", 0), ("middle", 6), ("bottom", 12)])
@pytest.mark.parametrize("method", ["pairwise", "group"])
def test_a_dead_node_is_named_instead_of_success(where, dead, method):
    with DeviceSession(url(12, extra=f"&fault=dead-node:{dead}")) as session:
        session.discover()
        with pytest.raises(ChainBroken) as caught:
            session.localize(method, force=True)
        sim = controller(session)
        truth = sim.snapshot()["chains"][0]["roms"]
        assert sim.snapshot()["bus"] == "data"
        assert {(n.pioa_latch, n.piob_latch) for n in sim.chains[0].nodes} == {(1, 1)}
        assert not session.snapshot().localized
    error = caught.value
    text = str(error)
    assert text.startswith("chain 0: the order breaks") and "(dead or silent)" in text
    assert error.bus == 0 and error.position == dead
    if where == "top":
        assert error.rom.hex() == truth[1] and f"above rung 1 ({truth[1]})" in text
        assert "12 of 13 rungs ordered" in text
    else:
        assert error.rom.hex() == truth[dead - 1]
        assert f"below rung {dead} ({truth[dead - 1]})" in text
        pieces = " + ".join(str(n) for n in (dead, 12 - dead) if n)
        assert f"{pieces} of 13 rungs ordered" in text
        assert [[r.hex() for r in p] for p in error.segments][0] == truth[:dead]


def test_a_dead_node_over_a_pty_is_one_line_and_exit_3(tmp_path, controller):
    options = ("--chains", "2", "--particles", "9", "--speed", "max", "--seed", "3", *controller)
    with virtual_chain(tmp_path, *options, "--fault", "dead-node:1.4") as (pty, state_file):
        result = device(pty, "localize")
        truth = read_state(state_file)
    assert result.returncode == 3, (result.stdout, result.stderr)
    lines = [line for line in result.stderr.splitlines() if "order breaks" in line]
    assert len(lines) == 1 and "Traceback" not in result.stderr
    rom = truth["chains"][1]["roms"][3]
    assert f"chain 1: the order breaks below rung 4 ({rom.upper()})" in lines[0]
    assert truth["bus"] == "data" and truth["motor"] == "off"


def test_two_chains_in_lockstep_over_a_pty(tmp_path):
    options = ("--chains", "2", "--particles", "20", "--speed", "max", "--seed", "4")
    with virtual_chain(tmp_path, *options) as (pty, state_file):
        result = device(pty, "localize")
        truth = read_state(state_file)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["chains"] == [c["roms"] for c in truth["chains"]]


@pytest.mark.slow  # about 2 s (group) and 6 s (pairwise)
@pytest.mark.parametrize("method", ["group", "pairwise"])
def test_no_strap_heats_past_a_quarter_of_its_unlock_heat_at_n_160(method):
    """The largest chain's heat, read from the simulator's snapshot in process: the content
    of its state file (hardware/sim/state.py ``snapshot``), without the 41,000 rewrites of
    that file a pairwise search at N = 160 costs (nine tenths of its time)."""
    with DeviceSession(url(160, seed=2)) as session:
        session.discover()
        report = session.localize(method, force=True)
        truth = controller(session).snapshot()
        assert session.chains() == [c["roms"] for c in truth["chains"]]
    peaks = truth["chains"][0]["heat_peak"]
    assert len(peaks) == 160
    assert max(peaks) > 0.0  # the probes did heat (the figure is measured, not absent)
    assert max(peaks) < 0.25, (max(peaks), report)


@pytest.mark.slow  # about 17 s: N = 30 through the firmware in simavr
def test_no_strap_heats_past_a_quarter_of_its_unlock_heat_through_the_firmware(tmp_path):
    """The firmware's probe window is long enough that only the host's pacing
    (hardware/driver/probe_heat.py) keeps its straps within the limit. N = 30: a strap
    reaches its steady state within a few dozen probes, so the length of the search does
    not matter (docs/hardware.md "Heat during localization"; its measured table: the
    firmware's peaks 0.138 / 0.142 at N = 30, 0.140 / 0.144 at N = 84); N = 160 is the test
    above's, on the Python controller.

    The pacer bounds each strap at the most current the profile allows; this chain's
    straps draw the nominal current, and heat from cold scales with the current squared
    (planner.mechanics.thermal ``steady_heat``), so paced they stay within the limit times
    (nominal / most)^2 (0.203). Unpaced they reach 0.235 at N = 30 (0.245 at N = 84): the
    plain 0.25 alone would not tell."""
    elf = str(firmware_elf())
    options = ("--particles", "30", "--speed", "max", "--seed", "2", "--firmware", elf)
    with virtual_chain(tmp_path, *options) as (pty, state_file), DeviceSession(pty) as session:
        session.discover()
        session.localize("group", force=True)
        truth = read_state(state_file)
        assert session.chains() == [c["roms"] for c in truth["chains"]]
    peaks = truth["chains"][0]["heat_peak"]
    assert len(peaks) == 30 and 0.0 < max(peaks) < PROBE_HEAT_LIMIT, max(peaks)
    profile = HardwareProfile()
    paced = PROBE_HEAT_LIMIT * (strap_current_ma(profile) / strap_current_range_ma(profile)[1]) ** 2
    assert max(peaks) <= paced, (max(peaks), paced)
