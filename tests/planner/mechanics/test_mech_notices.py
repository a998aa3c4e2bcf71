"""The fold analysis's problems carry their kind and figures (planner/notices.py), so the app
words them by code (app/web/panels/guidance.py); the cases are those of
test_mech_analysis.py and test_mech_wire_and_electrics.py."""

from __future__ import annotations

import pytest
from support.mech_helpers import display_plan

from chainfold.planner.mechanics import electrics
from chainfold.planner.mechanics.analysis import analyze_plan
from chainfold.planner.mechanics.paper_model import thread_force_limit_n
from chainfold.planner.mechanics.profile import HardwareProfile
from chainfold.planner.notices import code_of
from chainfold.planner.plan_model import MotorRun

P = HardwareProfile()


def _only(problems, code):
    found = [p for p in problems if code_of(p) == code]
    assert len(found) == 1, problems
    return found[0]


def test_thread_force():
    weak = P.with_(sma_force_n=0.05)  # straps that release 1.09 N, the fold needs 3.08 N
    analysis = analyze_plan(display_plan("L" + "S" * 139), weak, "top-to-bottom")
    notice = _only(analysis.problems, "thread_force")
    assert (notice.fields["chain"], notice.fields["run"], notice.fields["particle"]) == (0, 0, 0)
    assert notice.fields["f"] == pytest.approx(analysis.chains[0].unlock_force_n)
    assert notice.fields["limit"] == pytest.approx(thread_force_limit_n(weak))
    assert notice.fields["sma"] == weak.sma_force_n
    assert notice.startswith("chain 0: run 0 (particle 0) unlocks against F_w = 3.1 N")


def test_thread_strength():
    rigid = P.with_(straight_particles="rigid")
    analysis = analyze_plan(display_plan("L" + "S" * 139), rigid, "top-to-bottom")
    notice = _only(analysis.problems, "thread_strength")
    assert (notice.fields["chain"], notice.fields["run"], notice.fields["particle"]) == (0, 0, 0)
    assert notice.fields["f"] == pytest.approx(analysis.chains[0].peak_force_n)
    assert notice.fields["limit"] == rigid.thread_strength_n
    assert not [p for p in analysis.problems if code_of(p) == "thread_force"]


def test_motor_load():
    weak = P.with_(spool_max_torque_nmm=10.0)
    analysis = analyze_plan(display_plan("L" + "S" * 30), weak, "top-to-bottom")
    notice = _only(analysis.problems, "motor_load")
    assert notice.fields["f"] == pytest.approx(analysis.motor_load_peak_n)
    assert notice.fields["limit"] == pytest.approx(weak.motor_max_force_n)


def test_power_time():
    run = MotorRun(((0, 0), (0, 1), (1, 0), (1, 1)))
    analysis = analyze_plan(
        display_plan("LLS", "LLS"), P.with_(max_power_on_ms=1100.0), schedule=(run,)
    )
    notice = _only(analysis.problems, "power_time")
    assert dict(notice.fields) == pytest.approx(
        {"run": 0, "n": 2, "ms": 1139.4, "max": 1100}, abs=0.5
    )
    assert notice == (
        "run 0: folding 2 particles per chain needs 1139 ms of power, "
        "the straps and the device allow 1100 ms"
    )


def test_not_folded():
    analysis = analyze_plan(display_plan("LRS", "LLL", statuses=["ok", "overflow"]), P)
    notice = _only(analysis.problems, "not_folded")
    assert notice == "chain 1 is overflow and does not fold"
    assert notice.fields["chain"] == 1 and f"{notice.fields['status']}" == "overflow"


def test_supply():
    run = MotorRun(((0, 0), (0, 1), (1, 0), (1, 1)))
    per_strap = electrics.strap_current_range_ma(P)[1] / 1000
    small = P.with_(supply_current_a=3 * per_strap)
    analysis = analyze_plan(display_plan("LLS", "LLS"), small, schedule=(run,))
    notice = _only(analysis.problems, "supply")
    fields = notice.fields
    assert (fields["run"], fields["count"], fields["straps"], fields["most"]) == (0, 2, 2, 1)
    assert fields["amps"] == pytest.approx(electrics.run_current_a(small, 2, 2))
    assert fields["supply"] == pytest.approx(small.supply_current_a)
    assert notice.endswith("; at most 1 particle(s) per chain and run fit")
