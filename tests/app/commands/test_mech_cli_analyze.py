"""``chainfold analyze``: the report, --json, --compare, --profile, --write-schedule, bad input."""

from __future__ import annotations

import json

import pytest
from support.mech_helpers import display_plan, wavy_display

from chainfold.app.cli import main
from chainfold.planner.files import read_plan, write_plan, write_profile
from chainfold.planner.mechanics.profile import HardwareProfile


@pytest.fixture(scope="module")
def plan_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("analyze") / "plan.json"
    write_plan(wavy_display(chains=3, particles=30, height=80.0), path)
    return path


def test_text_report(plan_file, capsys):
    assert main(["analyze", str(plan_file)]) == 0
    out = capsys.readouterr().out
    assert "order plan" in out
    assert "mechanical advantage h/(2 delta) = 12.54" in out
    # the default profile: the rated wire's 1.47 N
    assert "2.55 N (0.26 kg)" in out and "31.9 N (3.26 kg)" in out
    assert "N = 2 sqrt(F_w/W_p) = 53.8" in out
    assert "T(1, 2) = 1672 ms at the measured t_mot 1050 ms" in out
    assert "678 ms at 14 RPM is at least 1749 ms" in out
    # the disagreements, with both numbers
    assert "printed 113 cycles" in out and "113.62 cycles (DISAGREES)" in out
    assert "printed 56 ms" in out and ">= 1127.14 ms (DISAGREES)" in out
    assert "printed 168 ms" in out and ">= 3381.43 ms (DISAGREES)" in out
    # the verdict at unlock and at the peak, each against its limit
    assert "feasible: at unlock F_w" in out and "against the straps' 31.9 N" in out
    assert "against the thread's 40 N" in out
    assert "280 mA unlocks in 421 ms (1.61 J), relocks 916 ms after" in out
    assert "at 15 V a strap draws 162 mA and never unlocks (it needs 164 mA)" in out
    assert "chain  status" in out and "\n    0  ok  " in out


def test_json_report_with_comparison(plan_file, capsys):
    assert main(["analyze", str(plan_file), "--json", "--compare", "--order", "optimised"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["analysis"]["order"] == "optimised"
    assert data["derived"]["thread_force_limit_n"] == pytest.approx(31.936, abs=1e-3)
    assert data["derived"]["fold_time_1_2_nominal_ms"] == 678.0  # as printed
    flagged = {c["key"]: c for c in data["paper_check"] if not c["agrees"]}
    assert set(flagged) == {
        "motor_ms_nominal",
        "fold_time_1_2_nominal_ms",
        "unfold_ms",
        "nominal_rpm",
        "encoder_cycles_chain",
        "max_chain_particles",
        "sma_force_n",
    }
    assert flagged["motor_ms_nominal"]["corrected"] == pytest.approx(1127.14, abs=0.01)
    assert flagged["fold_time_1_2_nominal_ms"]["corrected"] == pytest.approx(1749.14, abs=0.01)
    assert flagged["unfold_ms"]["corrected"] == pytest.approx(3381.43, abs=0.01)
    assert "0.263/14 min" in flagged["motor_ms_nominal"]["derivation"]
    heat = data["sma_heat"]
    assert heat["currents"]["nominal"]["unlock_ms"] == pytest.approx(421.0, abs=0.1)
    assert heat["currents"]["least"]["unlock_ms"] is None  # 15 V: never unlocks
    names = [v["profile"] for v in data["verdicts"]]
    assert names[0] == data["profile"]["name"] and len(names) == 2
    assert data["verdicts"][1]["thread_force_limit_n"] == pytest.approx(319.36, abs=0.01)
    for v in data["verdicts"]:  # each load against its own limit
        assert {"unlock_force_n", "strap_ok", "peak_force_n", "thread_ok", "motor_ok"} <= set(v)
    first = data["verdicts"][0]
    assert first["unlock_force_n"] == pytest.approx(data["analysis"]["unlock_force_n"])
    assert first["peak_force_n"] == pytest.approx(data["analysis"]["peak_force_n"])
    orders = [row["order"] for row in data["comparison"]]
    assert orders == ["bottom-to-top", "top-to-bottom", "optimised"]
    assert data["comparison"][0]["peak_ratio"] == 1.0
    optimised = data["comparison"][2]
    assert optimised["peak_force_n"] == pytest.approx(data["analysis"]["peak_force_n"])
    assert optimised["time_ratio"] <= 1.0


def test_profile_option_changes_the_figures(plan_file, tmp_path, capsys):
    profile = tmp_path / "weak.json"
    write_profile(HardwareProfile().with_(sma_force_n=0.01, name="weak"), profile)
    assert main(["analyze", str(plan_file), "--profile", str(profile), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["profile"]["name"] == "weak"
    assert data["analysis"]["feasible"] is False
    assert data["analysis"]["problems"]


def test_write_schedule_round_trips(plan_file, tmp_path, capsys):
    out = tmp_path / "scheduled.json"
    assert (
        main(["analyze", str(plan_file), "--order", "optimised", "--write-schedule", str(out)]) == 0
    )
    assert "wrote the optimised schedule" in capsys.readouterr().err
    written = read_plan(out)
    assert written.schedule is not None and len(written.schedule) >= 1
    # analysing the written plan in its own order gives the same schedule back
    assert main(["analyze", str(out), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["analysis"]["runs_count"] == len(written.schedule)


def test_missing_plan_is_one_line(tmp_path, capsys):
    assert main(["analyze", str(tmp_path / "nope.json")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no such plan file" in err


def test_bad_profile_is_one_line(plan_file, tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text('{"t_sma_ms": -5}')
    assert main(["analyze", str(plan_file), "--profile", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "t_sma_ms must be positive" in err


def test_bad_order_is_a_usage_error(plan_file, capsys):
    with pytest.raises(SystemExit) as stop:
        main(["analyze", str(plan_file), "--order", "sideways"])
    assert stop.value.code == 2
    assert "invalid choice" in capsys.readouterr().err


def test_unfoldable_schedule_in_the_file_is_one_line(tmp_path, capsys):
    from chainfold.planner.plan_model import MotorRun

    plan = display_plan("LRS", "RLS", schedule=(MotorRun(((0, 0), (1, 0))),))
    path = tmp_path / "p.json"
    write_plan(plan, path)
    assert main(["analyze", str(path)]) == 2
    assert "leaves 1 folded particle" in capsys.readouterr().err
