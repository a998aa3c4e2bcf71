"""The Python virtual controller in process, frame by frame: the current sense, the
reset-rung fault, the state file's heat, and folds that end one count short or go on
past dead centre with the power off."""

from __future__ import annotations

import math
import queue

import pytest

from chainfold.hardware.driver.onewire import MATCH_ROM
from chainfold.hardware.ds2413 import Latch, write_bytes
from chainfold.hardware.framing import CommandFrame, decode_reply, encode_command
from chainfold.hardware.sim.config import SimConfig
from chainfold.hardware.sim.device import VirtualController
from chainfold.hardware.sim.faults import parse_faults
from chainfold.hardware.sim.ports import QueuePort
from chainfold.planner.errors import InputError
from chainfold.planner.mechanics import thermal


class Bench:
    """A controller at speed max and its frames: ``do`` sends one and returns its reply."""

    def __init__(self, particles=3, faults=(), **options) -> None:
        self.config = SimConfig(
            particles=particles, speed=math.inf, faults=parse_faults(list(faults)), **options
        )
        self.incoming, self.outgoing = queue.Queue(), queue.Queue()
        self.states: list[dict] = []
        self.sim = VirtualController(
            self.config, QueuePort(self.incoming, self.outgoing), self.states.append
        )
        self.seq = 0
        self.chain = self.sim.chains[0]

    def do(self, name: str, *args: str):
        self.seq += 1
        self.incoming.put(encode_command(CommandFrame(self.seq, name, args)))
        self.sim.step(0, host_waiting=True)
        replies = []
        while not self.outgoing.empty():
            replies += [decode_reply(line) for line in self.outgoing.get().splitlines()]
        final = [r for r in replies if r.seq == self.seq and r.kind.value != "BUSY"]
        assert len(final) == 1, replies
        return final[0]

    def ok(self, name: str, *args: str) -> tuple[str, ...]:
        reply = self.do(name, *args)
        assert reply.kind.value == "OK", reply
        return reply.fields

    def feed(self, particle: int, side: str) -> None:
        """Write the safety rule's latch of one folder over the bus, as a host would."""
        rung = particle if side == "L" else particle + 1
        latch = Latch(lower=True) if side == "L" else Latch(upper=True)
        rom = self.chain.nodes[rung].rom.data
        self.ok("OW_RESET", "0")
        self.ok("OW_WRITE", "0", (bytes([MATCH_ROM]) + rom + write_bytes(latch)).hex().upper())
        assert self.ok("OW_READ", "0", "2")[0].startswith("AA")

    @property
    def cpp(self) -> float:
        return float(self.chain.cpp[0])


def test_current_is_the_spools_one_figure_and_counts_the_straps_that_heat():
    bench = Bench(particles=4)
    one = bench.config.strap_ma
    bench.feed(0, "L")
    bench.feed(2, "R")
    bench.ok("BUS", "POWER", "P", "100")
    (drawn,) = bench.ok("CURRENT")
    assert 2 * one <= float(drawn) < 2 * one + 20
    assert bench.sim.spool.current_ma()[0] == pytest.approx(2 * one, abs=20)
    bench.ok("BUS", "DATA")
    assert float(bench.ok("CURRENT")[0]) < 20


def test_a_reset_rung_drops_its_strap_from_the_current_and_folds_nothing():
    bench = Bench(particles=4, faults=["reset-rung:3"])
    bench.feed(0, "L")  # rung 0's PIOB: untouched
    bench.feed(2, "R")  # rung 3's PIOA: lost at the reset
    assert bench.chain.heating() == {0: "L", 2: "R"}  # the latches as written
    bench.ok("BUS", "POWER", "P", "1000")
    (drawn,) = bench.ok("CURRENT")
    assert bench.config.strap_ma <= float(drawn) < bench.config.strap_ma + 20  # one, not two
    bench.ok("WAIT", "430")
    reply = bench.do("MOTOR", "FOLD", "30", "2000", "100")  # stalls once particle 0 is in
    assert reply.fields[0] == "STALL"
    assert bench.chain.states == ["L", "S", "S", "S"]


def test_the_state_file_reports_protocol_3_and_each_particles_peak_heat():
    bench = Bench()
    bench.feed(1, "R")
    bench.ok("BUS", "POWER", "P", "1000")
    bench.ok("WAIT", "300")
    bench.ok("BUS", "DATA")
    bench.ok("WAIT", "500")
    state = bench.states[-1]
    assert state["protocol"] == 3
    peak = thermal.heat_after(0.0, bench.config.strap_ma, 300.0 + 1e-9, bench.config.profile)
    assert state["chains"][0]["heat_peak"] == [0.0, round(float(peak), 3), 0.0]
    assert 0.5 < peak < 1.0  # 300 ms at 280 mA: warm, not yet unlocked


def test_a_motor_run_one_count_short_leaves_the_particle_straight():
    bench = Bench()
    bench.feed(0, "L")
    bench.ok("BUS", "POWER", "P", "3000")
    bench.ok("WAIT", "430")
    short = math.ceil(bench.cpp) - 1  # 11 of 11.4 counts
    bench.ok("MOTOR", "FOLD", str(short), "2000", "100")
    assert bench.states[-1]["chains"][0]["particles"] == ["S", "S", "S"]
    bench.ok("MOTOR", "FOLD", str(short + 1), "2000", "100")
    assert bench.states[-1]["chains"][0]["particles"] == ["L", "S", "S"]


def test_past_dead_centre_the_fold_ends_with_the_power_off():
    bench = Bench()
    profile = bench.config.profile
    past = profile.dead_centre_counts_for_edge(bench.config.edge_mm)
    bench.feed(2, "R")
    bench.ok("BUS", "POWER", "P", "3000")
    bench.ok("WAIT", "430")
    bench.ok("MOTOR", "FOLD", str(past), "2000", "100")
    bench.ok("BUS", "DATA")
    bench.ok("WAIT", "3000")  # the strap relocks long before this
    assert not bench.chain.unlocked.any()
    bench.ok("MOTOR", "FOLD", str(math.ceil(bench.cpp)), "2000", "100")
    assert bench.chain.states == ["S", "S", "R"]
    # before dead centre the same run with the power off stalls
    again = Bench()
    again.feed(2, "R")
    again.ok("BUS", "POWER", "P", "3000")
    again.ok("WAIT", "430")
    again.ok("MOTOR", "FOLD", "1", "2000", "100")
    again.ok("BUS", "DATA")
    again.ok("WAIT", "3000")
    reply = again.do("MOTOR", "FOLD", str(math.ceil(again.cpp)), "2000", "100")
    assert reply.kind.value == "ERR" and reply.fields[0] == "STALL"
    assert again.chain.states == ["S", "S", "S"]


def test_reset_rung_replaces_brownout_and_names_a_rung_of_the_display():
    faults = parse_faults(["reset-rung:2", "reset-rung:1.3"])
    assert faults.reset_rungs == {(0, 2), (1, 3)}
    with pytest.raises(InputError, match="unknown fault 'brownout'.*reset-rung"):
        parse_faults(["brownout:1"])
    with pytest.raises(InputError, match="reset-rung 0.4 is not a rung"):
        SimConfig(particles=3, faults=parse_faults(["reset-rung:4"]))
    SimConfig(particles=3, faults=parse_faults(["reset-rung:3"]))  # the bottom rung
