"""The paper's formulas and printed figures, and the disagreements among them."""

from __future__ import annotations

import math

import pytest

from chainfold.planner.errors import InputError
from chainfold.planner.mechanics import paper_model as pm

P = pm.paper_profile()  # the paper's printed inputs: F_SMA 14.7 N


def test_mechanical_advantage_of_the_prototype_edge():
    # h / (2 delta) = 32.11 / 2.56 = 12.543; the paper prints 12.5.
    assert pm.mechanical_advantage(32.11, 1.28) == pytest.approx(12.54296875)
    assert round(pm.derived_figures().mechanical_advantage, 1) == 12.5


def test_strap_force_in_newtons_and_kilograms():
    # F_s = 2 * 14.7 N * cos 30 = 25.461 N, i.e. 25.461 / 9.81 = 2.595 kg.
    d = pm.derived_figures()
    assert d.spring_force_n == pytest.approx(2 * 14.7 * math.sqrt(3) / 2)
    assert d.spring_force_n == pytest.approx(25.46, abs=0.005)
    assert d.spring_force_kg == pytest.approx(2.60, abs=0.005)


def test_thread_force_limit_and_maximum_cantilever():
    # F_w = 12.543 * 25.461 = 319.36 N (32.55 kg); W_p = 4.5 g * 9.81 = 0.044145 N;
    # N = 2 sqrt(319.36 / 0.044145) = 2 * 85.05 = 170.1, so 170 particles.
    d = pm.derived_figures()
    assert d.thread_force_limit_n == pytest.approx(319.36, abs=0.005)
    assert d.thread_force_limit_kg == pytest.approx(32.55, abs=0.005)
    assert d.max_cantilever_particles == pytest.approx(170.11, abs=0.005)
    assert d.max_cantilever_particles_whole == 170


def test_cantilever_formula_inverts():
    # F_w l = (N l / 4)(N W_p)  <=>  N = 2 sqrt(F_w / W_p).
    force = pm.cantilever_thread_force_n(170.0, P.particle_weight_n)
    assert force == pytest.approx(170.0**2 * 0.044145 / 4)
    assert pm.max_cantilever_particles(force, P.particle_weight_n) == pytest.approx(170.0)


def test_fold_time_one_particle_two_switches():
    # T(1, 2) = 78 + 2*22 + 500 + 1050 = 1672 ms; with the paper's printed nominal t_mot
    # 78 + 44 + 500 + 56 = 678 ms (reproduced as printed, flagged by the checks below)
    assert pm.fold_time_ms(1, 2, P) == 1672.0
    assert pm.fold_time_ms(1, 2, P, nominal=True) == 678.0
    # the first operation of a session initialises the bus: 205 instead of 78 ms
    assert pm.fold_time_ms(1, 2, P, first=True) == 1672.0 - 78 + 205


def test_fold_time_refuses_negative_counts():
    with pytest.raises(InputError, match="N, k >= 0"):
        pm.fold_time_ms(-1, 2, P)


def test_sma_force_needed_is_the_inverse_of_the_limit():
    # At the limit F_w the wire must pull exactly F_SMA = 14.7 N.
    assert pm.sma_force_needed_n(pm.thread_force_limit_n(P), P) == pytest.approx(14.7)


def test_motor_speeds_and_revolutions():
    # 0.789 spool rev for 3 particles = 0.263 rev a particle; the encoder sits on its own
    # shaft, 3 turns per spool (main shaft) turn: at 1050 ms a particle the spool turns at
    # 0.263 / 1.05 s * 60 = 15.03 rpm, the encoder's shaft at 45.1 rpm
    d = pm.derived_figures()
    assert d.spool_revs_per_particle == pytest.approx(0.263)
    assert d.spool_rpm == pytest.approx(15.029, abs=0.001)
    assert d.encoder_shaft_rpm == pytest.approx(45.086, abs=0.001)
    assert d.encoder_cycles_per_spool_rev == 144
    assert d.thread_mm_per_particle == pytest.approx(33.033, abs=0.001)
    # at 14 RPM a particle takes 0.263 / 14 min = 1127 ms; three unfold in 3 t_mot
    assert d.motor_ms_at_nominal_rpm == pytest.approx(1127.14, abs=0.01)
    assert d.fold_time_1_2_at_nominal_rpm_ms == pytest.approx(1749.14, abs=0.01)
    assert d.unfold_ms == pytest.approx(3150.0)


def test_printed_figures_that_agree():
    agreeing = {c.key for c in pm.check_printed_figures() if c.agrees}
    assert agreeing == {
        "mechanical_advantage",
        "fold_time_1_2_ms",
        "encoder_cycles_particle",
        "spool_diameter_mm",
    }


@pytest.mark.parametrize(
    ("key", "printed", "corrected"),
    [
        ("motor_ms_nominal", 56.0, 1127.14),  # 0.263 rev / 14 rpm; 56 = 0.789 rev / 14 rev/s
        ("fold_time_1_2_nominal_ms", 678.0, 1749.14),  # 78 + 44 + 500 + 1127
        ("unfold_ms", 168.0, 3381.43),  # 3 x 1127 (168 = 3 x 56)
        ("nominal_rpm", 14.0, 15.03),  # the measured 1050 ms under PWM is already faster
    ],
)
def test_the_motor_figures_rest_on_slips(key, printed, corrected):
    check = {c.key: c for c in pm.check_printed_figures()}[key]
    assert check.printed == printed and not check.agrees and check.bound == ">="
    assert check.derived == pytest.approx(corrected, abs=0.01)
    data = check.to_dict()
    assert data["agrees"] is False and data["corrected"] == pytest.approx(corrected, abs=0.01)
    assert "DISAGREES" in check.sentence() and ">= " in check.sentence()


def test_the_slip_is_the_chains_revolutions_per_second():
    # 0.789 rev / (14 rev/s) = 56.4 ms: both slips together give the printed figure
    assert P.spool_revs / 14.0 * 1000 == pytest.approx(P.t_motor_nominal_ms, abs=0.5)
    assert pm.motor_ms_at_rpm(P) == pytest.approx(P.spool_revs / 3 / 14 * 60000)


def test_encoder_cycles_disagree_with_the_spool_revolutions():
    # 0.789 rev * 48 cycles/rev * 3 = 113.62 cycles, which rounds to 114, not the printed 113
    # (113 cycles would be 113 / 144 = 0.785 rev).
    wrong = {c.key: c for c in pm.disagreements()}["encoder_cycles_chain"]
    assert wrong.printed == 113
    assert wrong.derived == pytest.approx(113.616)
    text = wrong.sentence()
    assert "printed 113 cycles" in text and "113.62 cycles" in text and "DISAGREES" in text


def test_figure_check_rounding_rule():
    close = pm.FigureCheck("k", "x", 12.5, 12.549, "", 1, "d")
    far = pm.FigureCheck("k", "x", 12.5, 12.551, "", 1, "d")
    assert close.agrees and not far.agrees
    assert far.to_dict()["agrees"] is False


def test_chain_length_84_does_not_follow_from_the_cantilever_formula():
    # F_w = 12.54 * 25.46 N = 319.4 N, W_p = 4.5 g * 9.81 = 0.0441 N:
    # 2 sqrt(319.4 / 0.0441) = 170.1, so 170 particles. 84 is what the formula gives
    # without its factor 2 and with the printed advantage 12.5:
    # sqrt(12.5 * 25.46 / 0.0441) = 84.9. Both numbers are reported.
    check = {c.key: c for c in pm.check_printed_figures()}["max_chain_particles"]
    assert (check.printed, check.derived, check.agrees) == (84, 170, False)
    assert "printed 84 particles" in check.sentence() and "= 170.00 particles" in check.sentence()
    assert {c.key for c in pm.disagreements()} == {
        "encoder_cycles_chain",
        "max_chain_particles",
        "sma_force_n",
        "motor_ms_nominal",
        "fold_time_1_2_nominal_ms",
        "unfold_ms",
        "nominal_rpm",
    }
