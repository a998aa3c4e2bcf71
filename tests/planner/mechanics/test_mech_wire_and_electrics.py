"""The SMA wire's rated pull, the two bundled profiles' verdicts, the motor figures, the
strap current and localization threshold, and the supply's budget."""

from __future__ import annotations

import math

import pytest
from support.mech_helpers import display_plan

from chainfold.app.cli import main
from chainfold.assets import bundled_path
from chainfold.hardware.settings import DriverSettings
from chainfold.hardware.sim.config import SimConfig
from chainfold.planner.files import read_profile, write_plan
from chainfold.planner.mechanics import electrics
from chainfold.planner.mechanics import paper_model as pm
from chainfold.planner.mechanics.analysis import analyze_plan
from chainfold.planner.mechanics.profile import HardwareProfile
from chainfold.planner.mechanics.verdict import verdict

P = HardwareProfile()
RATED = read_profile(bundled_path("profiles", "rated-wire"))
PROTO = read_profile(bundled_path("profiles", "prototype"))


def test_the_papers_wire_pull_is_ten_times_a_rated_wire():
    # 14.7 N over pi (0.05 mm)^2 = 7.854e-3 mm^2 is 1872 MPa; 172 MPa gives 1.351 N and
    # actuator tables give 150 gf = 1.4715 N at 180 mA.
    assert pm.wire_stress_mpa(14.7, 100.0) == pytest.approx(14.7 / (math.pi * 0.05**2))
    assert pm.wire_stress_mpa(14.7, 100.0) == pytest.approx(1871.6, abs=0.1)
    assert pm.rated_pull_n(100.0) == pytest.approx(1.351, abs=1e-3)
    check = {c.key: c for c in pm.check_printed_figures()}["sma_force_n"]
    assert not check.agrees and check.derived == pytest.approx(1.4715)
    assert "1872 MPa" in check.sentence()


def test_rated_wire_profile_limits_the_thread_force_to_32_n():
    assert RATED.sma_force_n == 1.47
    assert pm.thread_force_limit_n(RATED) == pytest.approx(31.94, abs=0.01)
    assert RATED == P  # the default profile is the rated wire
    # the prototype as printed differs in the pull alone (14.7 N, 10 x the rated one)
    assert PROTO.sma_force_n == 14.7
    assert PROTO.with_(name=P.name, sma_force_n=P.sma_force_n) == P
    assert pm.thread_force_limit_n(PROTO) == pytest.approx(319.36, abs=0.01)


def test_verdicts_side_by_side():
    # a strip of 40 triangles held by the top fold, 13.5 g particles: the swing peaks at
    # 3 x 22.47 N at the spool (22.47 N for 4.5 g by virtual work). Both profiles meet the
    # same loads; they differ in what the straps release: the printed 14.7 N pull's
    # 319.4 N holds the tension at unlock, a rated wire's 31.9 N does not.
    plan = display_plan("LL" + "RL" * 20, mass_g=13.5)
    proto, rated = verdict(plan, PROTO), verdict(plan, RATED)
    assert rated.peak_force_n == pytest.approx(3 * 22.47, abs=0.1)
    assert (proto.unlock_force_n, proto.peak_force_n) == (rated.unlock_force_n, rated.peak_force_n)
    assert proto.strap_ok and not rated.strap_ok
    # the thread's 40 N breaks under both: neither folds
    assert not proto.thread_ok and not proto.feasible and not rated.feasible
    # forces scale with the weight: the lightest whose straps unlock is mass * limit / load
    assert rated.lightest_mass_g == pytest.approx(13.5 * 31.94 / rated.unlock_force_n, rel=1e-3)
    lighter = display_plan("LL" + "RL" * 20, mass_g=rated.lightest_mass_g * 0.999)
    assert verdict(lighter, RATED).strap_ok
    # the longest cantilever a rated wire can hold, by virtual work: N (N + 2) W / (4 cos 30)
    n = rated.longest_cantilever
    w = 13.5 / 1000 * 9.81
    assert pm.cantilever_virtual_work_n(n, w) <= 31.94 < pm.cantilever_virtual_work_n(n + 1, w)
    assert "does NOT fold" in rated.sentence()


def test_cli_prints_both_verdicts(tmp_path, capsys):
    path = tmp_path / "plan.json"
    write_plan(display_plan("LL" + "RL" * 20, mass_g=13.5), path)
    assert main(["analyze", str(path)]) == 0
    out = capsys.readouterr().out
    assert "prototype as printed" in out and "at unlock 33.7 N of the straps' 319.4 N" in out
    assert "rated 100 um NiTi wire" in out and "at unlock 33.7 N of the straps' 31.9 N" in out
    assert out.count("does NOT fold") == 2  # the thread (67.4 N > 40 N) under both
    assert "motor: peak load" in out and "ABOVE the limit" in out


def test_motor_figures():
    d = pm.derived_figures()
    # 0.789 spool rev / 3 particles in 1050 ms: the spool turns at 15.03 rpm, the encoder's
    # shaft through the 1:3 gear at 45.1 rpm
    assert d.spool_rpm == pytest.approx(0.789 / 3 / 1.05 * 60, rel=1e-12)
    assert d.encoder_shaft_rpm == pytest.approx(3 * d.spool_rpm, rel=1e-12)
    assert d.spool_diameter_from_thread_mm == pytest.approx(99.1 / (math.pi * 0.789))
    check = {c.key: c for c in pm.check_printed_figures()}
    assert check["spool_diameter_mm"].agrees  # 39.98 mm rounds to the profile's 40
    assert d.thread_mm_per_particle == pytest.approx(P.measured_edge_mm, abs=0.01)


def test_counts_and_motor_time_scale_with_the_edge():
    assert P.counts_for_edge(P.measured_edge_mm) == pytest.approx(113 / 3)
    assert P.counts_for_edge(10.0) == pytest.approx(113 / 3 * 10 / 33.03)
    assert P.motor_ms_for_edge(10.0) == pytest.approx(1050 * 10 / 33.03)


def test_motor_limit_from_the_spool_torque():
    # torque / spool radius: 981 N mm / 20 mm = 49.05 N; no torque, no limit
    assert P.motor_max_force_n == pytest.approx(49.05)
    assert P.with_(spool_max_torque_nmm=400.0).motor_max_force_n == pytest.approx(20.0)
    assert P.with_(spool_max_torque_nmm=None).motor_max_force_n is None


def test_strap_current_by_hand():
    # the H-bridge path: zener, one diode, the strap, two MOSFETs:
    # (20 - 5.6 - 0.7) V / (48.83 + 2 * 0.05) Ohm = 279.99 mA, the paper's 280 mA at 20 V
    assert (P.sma_voltage_v, P.strap_resistance_ohm, P.switch_on_ohm) == (20.0, 48.83, 0.05)
    assert electrics.strap_current_ma(P) == pytest.approx(13.7 / 48.93 * 1000)
    assert electrics.strap_current_ma(P) == pytest.approx(280.0, abs=0.05)
    # 18 V: 11.7 V / 48.93 Ohm = 239.1 mA; 15 V: 8.7 / 48.93 = 177.8 mA; below the drops 0
    assert electrics.strap_current_ma(P, 18.0) == pytest.approx(239.12, abs=0.01)
    assert electrics.strap_current_ma(P, 15.0) == pytest.approx(177.80, abs=0.01)
    assert electrics.strap_current_ma(P, 6.0) == 0.0
    # the switches' on-resistance is in the path: without it 13.7 / 48.83 = 280.6 mA
    assert electrics.strap_current_ma(P.with_(switch_on_ohm=0.0)) == pytest.approx(280.56, abs=0.01)


def test_strap_current_range_by_hand():
    # least: 15 V, +10 %: 8.7 / (53.713 + 0.1) = 161.67 mA; most: 20 V, -10 %:
    # 13.7 / (43.947 + 0.1) = 311.03 mA
    least, most = electrics.strap_current_range_ma(P)
    assert least == pytest.approx(161.67, abs=0.01)
    assert most == pytest.approx(311.03, abs=0.01)
    assert electrics.bus_current_range_ma(P, 0) == (0.0, 0.0)
    assert electrics.bus_current_range_ma(P, 3) == pytest.approx((3 * least, 3 * most))
    with pytest.raises(ValueError):
        electrics.bus_current_range_ma(P, -1)


def test_open_threshold_has_margins_on_both_sides():
    threshold = electrics.open_threshold_ma(P)
    least, _ = electrics.strap_current_range_ma(P)
    assert threshold == pytest.approx(80.84, abs=0.01)  # half the least one-strap current
    noise = SimConfig().current_noise_ma
    assert threshold > 20 * noise  # an open bus reads noise only
    assert DriverSettings().threshold_ma(P) == threshold
    assert DriverSettings(probe_threshold_ma=120.0).threshold_ma(P) == 120.0


@pytest.mark.parametrize("volts", [15.0, 16.5, 18.0, 20.0])
def test_one_and_a_half_baselines_tell_one_strap_from_two(volts):
    # within one probe the bus voltage is the same: the baseline is one strap at its
    # coolest (-10 %) at the most, two straps at their hottest (+10 %) at the least
    r = P.strap_resistance_ohm
    one_most = electrics.strap_current_ma(P, volts, r * 0.9)
    one_least = electrics.strap_current_ma(P, volts, r * 1.1)
    threshold = electrics.extra_strap_threshold_ma(one_most)
    assert one_most < threshold < 2 * one_least
    # by hand at 15 V: 1.5 x 197.52 = 296.3 mA < 2 x 161.67 = 323.3 mA
    if volts == 15.0:
        assert (threshold, 2 * one_least) == pytest.approx((296.28, 323.34), abs=0.01)
    # a baseline of one strap at its least stays a third below its own threshold
    assert one_least / electrics.extra_strap_threshold_ma(one_least) == pytest.approx(2 / 3)


def test_no_fixed_threshold_separates_one_strap_from_two_across_the_supply_range():
    # why the threshold follows the probe's baseline: two straps at 15 V draw less than
    # 1.5 x one strap at 20 V
    least, most = electrics.strap_current_range_ma(P)
    assert 2 * least < 1.5 * most
    with pytest.raises(ValueError):
        electrics.extra_strap_threshold_ma(-1.0)


def test_simulator_draws_the_profiles_strap_current():
    config = SimConfig()
    assert config.strap_ma == pytest.approx(electrics.strap_current_ma(P))
    assert config.strap_ma > DriverSettings().threshold_ma(P) * 2


def test_supply_and_sense_budget_by_hand():
    # 311.03 mA at the most per strap: a bus's 2500 mA sense reads 8 straps; 20 A over
    # 24 buses is 2.68 straps per bus, so 2; over 2 buses 32, the sense's 8 decides
    assert electrics.max_particles_per_chain(P, 24) == 2
    assert electrics.max_particles_per_chain(P, 2) == 8
    assert electrics.max_particles_per_chain(P.with_(supply_current_a=10.0), 24) == 1
    assert electrics.max_particles_per_chain(P.with_(supply_current_a=7.0), 24) == 0
    assert electrics.max_particles_per_chain(P, 0) == 0
    assert electrics.run_current_a(P, 24, 2) == pytest.approx(24 * 2 * 0.31103, abs=1e-4)


def test_group_size_leaves_room_for_the_probed_rungs_own_strap():
    # |G| + 1 straps per bus: 8 fit one bus's sense, so 7 candidates; 24 buses at once
    # share 20 A: 2 straps per bus, 1 candidate; 64 buses: not one strap each, 0
    assert electrics.max_group_size(P, 1) == 7
    assert electrics.max_group_size(P, 24) == 1
    assert electrics.max_group_size(P, 64) == 0
    assert electrics.max_group_size(P.with_(sense_max_ma=5000.0), 2) == 15
    with pytest.raises(ValueError):
        electrics.max_group_size(P, 0)


def test_docstring_examples_hold():
    import doctest

    result = doctest.testmod(electrics)
    assert result.attempted >= 2 and result.failed == 0


def test_a_small_supply_is_reported():
    from chainfold.planner.plan_model import MotorRun

    plan = display_plan("LLS", "LLS")
    run = MotorRun(((0, 0), (0, 1), (1, 0), (1, 1)))
    per_strap = electrics.strap_current_range_ma(P)[1] / 1000
    small = P.with_(supply_current_a=3 * per_strap)  # 3 straps, the run heats 4
    analysis = analyze_plan(plan, small, schedule=(run,))
    assert not analysis.feasible
    assert any("draw 1.2 A, the supply delivers" in p for p in analysis.problems)  # 4 x 311 mA
    assert any("at most 1 particle(s) per chain" in p for p in analysis.problems)
    tiny = P.with_(supply_current_a=per_strap)
    assert any("not even one" in p for p in analyze_plan(plan, tiny).problems)
    # the optimiser never batches beyond the supply
    assert all(r.timing.particles == 1 for r in analyze_plan(plan, small, "optimised").runs)


def test_thread_verdict_from_another_profiles_analysis_agrees():
    from chainfold.planner.mechanics.verdict import thread_verdict

    plan = display_plan("LL" + "RL" * 20, mass_g=13.5)
    analysis = analyze_plan(plan, P, "plan")
    quick, full = thread_verdict(plan, analysis, RATED), verdict(plan, RATED)
    assert (quick.feasible, quick.peak_force_n) == (full.feasible, full.peak_force_n)
    assert quick.lightest_mass_g == pytest.approx(full.lightest_mass_g)
