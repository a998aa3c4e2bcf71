"""The co-simulation's pin-driven mechanics (hardware/sim/spool.py), hand-worked,
and the virtual chain's refusals of the new options."""

from __future__ import annotations

import subprocess

import pytest
from support.hw_helpers import CLI

from chainfold.hardware.protocol import BusMode, MotorMode
from chainfold.hardware.sim.chain import END_SLACK
from chainfold.hardware.sim.config import SimConfig
from chainfold.hardware.sim.device import VirtualController
from chainfold.hardware.sim.faults import parse_faults
from chainfold.hardware.sim.spool import Spool, powered_from_pins
from chainfold.planner.mechanics.thermal import unlock_time_ms


def world(particles=3, faults=()):
    config = SimConfig(particles=particles, faults=parse_faults(list(faults)))
    controller = VirtualController(config, port=None)
    return config, controller.chains[0], Spool(config, controller.chains)


def feed(chain, particle, side):
    """Every rung at its power-up latches (idle), then ``particle``'s feeding node HIGH:
    rung p's PIOB for 'L', rung p+1's PIOA for 'R' (docs/hardware.md "The strap circuit")."""
    for node in chain.nodes:
        node.power_up()
    if side == "L":
        chain.nodes[particle].piob_latch = 0
    else:
        chain.nodes[particle + 1].pioa_latch = 0


def test_commutator_pins_power_one_bus_each():
    # bit 2j: bus j's power switch; bit 2j+1: its data-line disconnect (no power)
    assert powered_from_pins(0b000000, 3) == [False] * 3
    assert powered_from_pins(0b110011, 3) == [True, False, True]
    assert powered_from_pins(0b10, 1) == [False]


def test_a_locked_chain_stalls_the_spool_and_power_shows_one_strap_current():
    config, chain, spool = world()
    feed(chain, 1, "L")
    spool.step(10.0, 1.0, True, 0b11)  # powered for 10 ms: far below t_SMA
    assert spool.bus is BusMode.POWER and spool.motor is MotorMode.FOLD
    assert spool.thread == 0.0 and spool.encoder_steps() == 0  # nothing unlocked: stall
    # one strap heats: its current (from the profile, 280 mA at 20 V) + noise
    assert config.strap_ma <= spool.current_ma()[0] < config.strap_ma + 20
    spool.step(1.0, 0.0, True, 0)
    assert spool.bus is BusMode.DATA and spool.current_ma()[0] < 20


def test_an_unlocked_particle_folds_at_duty_times_nominal_speed():
    config, chain, spool = world()
    feed(chain, 2, "R")
    spool.step(unlock_time_ms(config.profile, config.strap_ma), 0.0, True, 0b01)  # unlocks
    nominal = config.profile.t_motor_nominal_ms
    for _ in range(100):
        spool.step(nominal / 100 * 2, 0.5, True, 0b01)  # half duty: twice as long
    cpp = config.profile.counts_for_edge(config.edge_mm)  # counts scale with l
    # it folds at its counts, then its soft end stop takes up to END_SLACK more and stalls
    # (within the one 1 % step that wound it past the stop)
    step = spool.rate * 0.5 * nominal / 100 * 2
    assert cpp <= spool.thread <= cpp + END_SLACK + step
    assert spool.encoder_steps() == int(spool.thread * 4 + 1e-9)
    assert chain.states == ["S", "S", "R"]
    # unwinding at full duty to the end stop straightens it and closes the switch
    spool.step(0.0, 0.0, False, 0)
    while not spool.end_stop:
        spool.step(5.0, 1.0, False, 0)
    assert chain.states == ["S"] * 3 and spool.motor is MotorMode.RELEASE


def test_encoder_slip_is_missed_at_the_start_of_each_winding_run():
    config, chain, spool = world(faults=["encoder-slip:2"])
    feed(chain, 0, "L")
    spool.step(unlock_time_ms(config.profile, config.strap_ma), 0.0, True, 0b01)
    spool.step(10.0, 1.0, True, 0b01)
    assert spool.encoder == pytest.approx(spool.thread - 2.0)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (("--firmware", "/no/such.elf"), "no firmware ELF at /no/such.elf"),
        (("--onewire-adapter", "ds2480b", "--chains", "2"), "serves one bus"),
        (("--onewire-adapter", "ds2480b", "--firmware", "x.elf"), "exclude each other"),
    ],
)
def test_virtual_chain_refuses_bad_new_options_with_exit_2(options, message):
    result = subprocess.run(
        [*CLI, "virtual-chain", *options], capture_output=True, text=True, timeout=30
    )
    assert result.returncode == 2
    assert message in result.stderr and "Traceback" not in result.stderr
    assert result.stdout == ""
