"""The driver in-process against the chainfoldsim:// virtual chain (judged by its ground truth)."""

import threading

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from support.hw_helpers import EDGE, make_plan

from chainfold.hardware.driver.job import JobState
from chainfold.hardware.driver.operations import heating_bounds_ma
from chainfold.hardware.driver.ports import list_device_ports
from chainfold.hardware.driver.session import DeviceSession
from chainfold.hardware.driver.timing import fold_time_model
from chainfold.hardware.errors import DeviceFault, EmergencyStopped, JobAborted, PlanMismatch
from chainfold.hardware.rom import RomId
from chainfold.hardware.settings import DriverSettings, MotorSpeed
from chainfold.planner.mechanics import thermal
from chainfold.planner.mechanics.fold_time import plan_sides, switch_writes
from chainfold.planner.mechanics.profile import HardwareProfile


def session(chains=1, particles=4, speed="max", **settings):
    url = f"chainfoldsim://?chains={chains}&particles={particles}&seed=2&speed={speed}"
    s = DeviceSession(url, settings=DriverSettings(**settings))
    s.connect()
    return s


def truth(s):
    return s.rig.link.port.controller.snapshot()


@pytest.mark.parametrize("speed", [MotorSpeed.MEASURED, MotorSpeed.NOMINAL])
def test_simulated_fold_times_follow_the_paper_model(speed):
    s = session(particles=4, motor_speed=speed)
    plan = make_plan(["LRLS"])
    job = s.fold(plan)
    # the driver writes what the fold-time model counts (bridges.plan_latches, from the
    # idle latches localization leaves). By hand, bottom to top: particle 2 'L': rung 2's
    # lower node HIGH (1 write); particle 1 'R': rung 2's upper HIGH, its lower LOW again
    # (the same rung: 1); particle 0 'L': rung 0's lower HIGH, rung 2 back to idle (2)
    ks = [w[0] for w in switch_writes(plan.effective_schedule(), plan_sides(plan))]
    assert [t.switches for t in job.timings] == ks == [1, 1, 2]
    profile = HardwareProfile()
    t_mot = profile.t_motor_per_particle_ms if speed is MotorSpeed.MEASURED else 56.0
    # a 10 mm particle takes up 10 mm of thread: 11.4 counts, t_mot * 10 / 33.03
    scale = EDGE / profile.measured_edge_mm
    for timing in job.timings[1:]:  # the first run starts in sync: no re-synchronising reset
        model = fold_time_model(1, timing.switches, profile, speed) - t_mot * (1 - scale)
        # the motor stops on whole encoder counts: 11 or 12 for 11.4 per particle
        assert abs(timing.time_ms - model) <= t_mot / profile.counts_per_particle + 1e-6
    assert round(fold_time_model(1, 2, profile, speed)) == (1672 if t_mot > 100 else 678)
    assert truth(s)["chains"][0]["particles"] == list("LRLS")
    s.close()


def test_abort_between_runs_then_resume_from_the_last_completed_run():
    s = session(particles=4)
    plan = make_plan(["RRLS"])
    abort = threading.Event()
    seen = []

    def on_progress(progress):
        seen.append(progress.state)
        if progress.completed_runs == 1:
            abort.set()

    with pytest.raises(JobAborted, match="after run 1 of 3"):
        s.fold(plan, on_progress=on_progress, abort=abort)
    assert truth(s)["chains"][0]["particles"] == list("SSLS")  # bottom first
    assert JobState.ABORTED in seen
    job = s.fold(plan)  # the same plan again: resume
    assert job.completed == 3 and job.progress.state is JobState.DONE
    assert truth(s)["chains"][0]["particles"] == list("RRLS")
    assert s.snapshot().particles == (tuple("RRLS"),)
    with pytest.raises(PlanMismatch, match="already folded"):
        s.fold(make_plan(["RRLS"]))
    s.unfold()
    assert truth(s)["chains"][0]["particles"] == ["S"] * 4
    s.close()


def test_pause_holds_between_runs_until_cleared():
    s = session(particles=3)
    pause = threading.Event()
    states = []

    def on_progress(progress):
        states.append(progress.state)
        if progress.completed_runs == 1 and not pause.is_set() and JobState.PAUSED not in states:
            pause.set()
            threading.Timer(0.2, pause.clear).start()

    job = s.fold(make_plan(["LLS"]), on_progress=on_progress, pause=pause)
    assert JobState.PAUSED in states and job.progress.state is JobState.DONE
    assert truth(s)["chains"][0]["particles"] == list("LLS")
    s.close()


def test_emergency_stop_from_another_thread_ends_the_fold_with_everything_off():
    s = session(particles=3, speed="5")  # a run takes about 0.3 s of real time
    s.localize()
    timer = threading.Timer(0.15, s.emergency_stop)
    timer.start()
    with pytest.raises(EmergencyStopped):
        s.fold(make_plan(["LRS"]))
    timer.join()
    state = truth(s)
    assert state["motor"] == "off" and state["bus"] == "data"
    s.close()


def test_calibration_measures_counts_and_the_unlock_time():
    s = session(particles=3)
    calibration = s.calibrate()
    # the sim's 10 mm particle takes 37.67 * 10 / 33.03 = 11.4 counts plus one of end
    # slack: the encoder stops at 12
    assert calibration.counts_per_particle == 12
    assert calibration.t_sma_min_ms == pytest.approx(421, abs=6)
    assert calibration.t_sma_ms == pytest.approx(500, abs=8)
    assert truth(s)["chains"][0]["particles"] == ["S"] * 3
    assert s.device_profile().chains[0] == tuple(s.rig.chains[0].rungs)
    s.close()


def test_port_list_offers_the_virtual_chain_first():
    ports = list_device_ports()
    assert ports[0].virtual and ports[0].url.startswith("chainfoldsim://")


def test_scattered_counts_still_fold_the_plan():
    # +-0.6 counts a particle (the paper's +-2 of 37.7, scaled to 10 mm particles): within
    # the snap one count early, so every particle folds; the driver follows the encoder
    url = "chainfoldsim://?chains=1&particles=6&seed=4&speed=max&scatter=0.6"
    s = DeviceSession(url)
    s.connect()
    counts = s.rig.link.port.controller.chains[0].cpp
    assert len(set(counts.round(6))) == 6 and abs(counts - counts.mean()).max() <= 0.6
    s.fold(make_plan(["RLLRLS"]))
    assert truth(s)["chains"][0]["particles"] == list("RLLRLS")
    s.close()


@st.composite
def mixed_plans(draw):
    """C chains of N particles, K folded in each (random sides and places), and a schedule
    of random batches (the same sizes in every chain) in a random order per chain."""
    chains, n = draw(st.integers(1, 2)), draw(st.integers(2, 6))
    k = draw(st.integers(1, n))
    folds, orders = [], []
    for _ in range(chains):
        places = sorted(draw(st.permutations(range(n)))[:k])
        sides = draw(st.lists(st.sampled_from("LR"), min_size=k, max_size=k))
        text = ["S"] * n
        for p, side in zip(places, sides, strict=True):
            text[p] = side
        folds.append("".join(text))
        orders.append(draw(st.permutations(places)))
    sizes, left = [], k
    while left:
        sizes.append(draw(st.integers(1, min(3, left))))
        left -= sizes[-1]
    schedule, start = [], 0
    for size in sizes:
        schedule.append([(j, i) for j in range(chains) for i in orders[j][start : start + size]])
        start += size
    return folds, schedule


@settings(max_examples=30, deadline=None)
@given(mixed_plans())
def test_random_mixed_side_schedules_fold_the_plan(case):
    # the driver's latches, the virtual chain's own circuit model and its mechanics agree:
    # the ground truth ends as the plan, whatever sides each run mixes
    folds, schedule = case
    s = session(chains=len(folds), particles=len(folds[0]))
    try:
        s.fold(make_plan(folds, schedule))
        assert [c["particles"] for c in truth(s)["chains"]] == [list(f) for f in folds]
    finally:
        s.close()


def _recording(s) -> list[tuple[str, ...]]:
    """Every command the session's link sends from now on, as (NAME, ARG...)."""
    sent: list[tuple[str, ...]] = []
    command = s.rig.link.command

    def record(name, *args, **options):
        sent.append((name.value, *(str(a) for a in args)))
        return command(name, *args, **options)

    s.rig.link.command = record
    return sent


def test_a_fold_operation_keeps_the_power_on_only_until_the_hinge_is_past_dead_centre():
    s = session(particles=3)
    s.localize()
    sent = _recording(s)
    s.fold(make_plan(["LSS"]))
    profile = s.profile
    one_wire = ("OW_RESET", "OW_WRITE", "OW_READ", "OW_ACCESS", "STATUS")
    after_writes = [c for c in sent if c[0] not in one_wire]
    cpp = profile.counts_for_edge(EDGE)  # 11.4 counts: dead centre after 2 (at least 2)
    t_mot = profile.t_motor_per_particle_ms * cpp / profile.counts_per_particle
    power_ms = profile.power_request_ms(1, t_mot, profile.t_sma_ms, EDGE)
    dead_centre_ms = profile.dead_centre_timeout_ms(1, t_mot, EDGE)
    assert [c[:3] for c in after_writes] == [
        ("BUS", "POWER", "P"),
        ("CURRENT",),
        ("WAIT", "498"),  # t_SMA less the current's 2 ms sample
        ("MOTOR", "FOLD", "2"),  # to the dead centre, with power
        ("BUS", "DATA"),
        ("MOTOR", "FOLD", "12"),  # the rest with the power off: 11.4 counts, rounded up
    ]
    assert after_writes[0][3] == f"{power_ms:.0f}" and after_writes[3][3] == f"{dead_centre_ms:.0f}"
    state = truth(s)
    assert state["chains"][0]["particles"] == list("LSS")
    # the strap's heat peaked when the power went off: far below the heat of a power phase
    # through the whole motor run (the old operation), and below the strap's limit
    peak = max(state["chains"][0]["heat_peak"])
    assert 1.0 <= peak < profile.strap_max_heat_fraction
    through_run = thermal.heat_after(0.0, 280.0, profile.t_sma_ms + t_mot, profile)
    assert peak < through_run - 0.15
    s.close()


def test_a_rung_that_loses_its_latches_stops_the_run_before_the_motor_turns():
    # 'L' folder 0 is fed by rung 0's lower node; that rung resets at power-on: nothing
    # heats, the current check stops the run, the motor never runs, nothing folds
    # (the resets break localization's probes too: the order is taken from the truth)
    url = "chainfoldsim://?chains=1&particles=4&seed=2&speed=max&fault=reset-rung:0"
    s = DeviceSession(url)
    s.connect()
    s.discover()
    s.rig.chains[0].rungs = [RomId.from_hex(h) for h in truth(s)["chains"][0]["roms"]]
    s.rig.chains[0].localized = True
    with pytest.raises(DeviceFault, match="fewer straps heat than planned") as caught:
        s.fold(make_plan(["LSSS"]))
    assert "\n" not in str(caught.value) and caught.value.exit_code == 3
    state = truth(s)
    assert state["chains"][0]["particles"] == ["S"] * 4 and state["encoder"] == 0
    assert state["bus"] == "data" and state["motor"] == "off"
    rungs = s.rig.chains[0].rungs
    assert all(s.rig.bank.known[rom] is None for rom in rungs)  # rewritten next time
    s.close()


def test_a_strap_the_plan_did_not_ask_for_stops_the_run_before_the_motor_turns():
    s = session(particles=4)
    s.localize()
    # rung 2's lower node HIGH behind the host's back (it believes rung 2 idle): particle
    # 2's left strap heats along with the planned folder 0
    sim = s.rig.link.port.controller
    rung = next(n for n in sim.chains[0].nodes if n.rom == s.rig.chains[0].rungs[2])
    rung.piob_latch = 0
    with pytest.raises(DeviceFault, match="another strap heats"):
        s.fold(make_plan(["LSSS"]))
    state = truth(s)
    assert state["chains"][0]["particles"] == ["S"] * 4 and state["encoder"] == 0
    assert state["bus"] == "data" and state["motor"] == "off"
    s.close()


def test_a_strap_lost_from_a_two_strap_run_is_caught_against_the_buses_own_reference():
    """Over the supply's whole range one strap (at most 311 mA) and two (at least 2 x 162
    less the margin: 243 mA) overlap, so the profile alone cannot see one of two missing;
    the current one strap drew in the run before (280 mA) can (two: at least 458 mA)."""
    s = session(particles=4)
    s.localize()
    sim = s.rig.link.port.controller
    rung_1 = next(n for n in sim.chains[0].nodes if n.rom == s.rig.chains[0].rungs[1])
    bus_power = s.rig.controller.bus_power
    powered = []

    def reset_rung_1_in_run_2(polarities, max_ms):
        powered.append(max_ms)
        if len(powered) == 2:
            rung_1.power_up()  # rung 1 resets as the second run's power comes on
        bus_power(polarities, max_ms)

    s.rig.controller.bus_power = reset_rung_1_in_run_2
    plan = make_plan(["LLLL"], [[(0, 2), (0, 3)], [(0, 0), (0, 1)]])
    with pytest.raises(DeviceFault, match="draws 28[0-9] mA.*fewer straps heat than planned"):
        s.fold(plan)
    assert heating_bounds_ma(s.profile, 2)[0] < 280 < heating_bounds_ma(s.profile, 2, 280)[0]
    state = truth(s)
    assert state["chains"][0]["particles"] == list("SSLL")  # run 2 never turned the motor
    assert state["bus"] == "data" and state["motor"] == "off"
    s.close()


def test_a_run_whose_power_phase_would_overheat_the_straps_is_refused_before_any_write():
    # five 10 mm particles per run: 1348 ms of power, the hottest strap's limit is 1287 ms
    s = session(particles=5)
    s.localize()
    writes = s.rig.bank.writes
    plan = make_plan(["LLLLL"], [[(0, i) for i in range(5)]])
    with pytest.raises(DeviceFault, match="the straps survive 1287 ms"):
        s.fold(plan)
    assert s.rig.bank.writes == writes  # nothing written, nothing powered
    state = truth(s)
    assert state["chains"][0]["particles"] == ["S"] * 5 and state["bus"] == "data"
    s.close()
