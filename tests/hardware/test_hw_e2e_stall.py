"""End to end over a pty: a plan the statics call infeasible stalls on the virtual chain
(which judges from its own mechanics) with a clear error, exit 3, motor and power off;
the same display folded in a feasible order folds. Which order is the feasible one is the
statics' verdict (judged at the strap's unlock, docs/mechanics.md); the test only asks
that exactly one of the two is, and that the virtual chain agrees with it."""

import dataclasses
import signal

import pytest
from support.hw_helpers import device, make_plan, read_state, virtual_chain

from chainfold.planner.files import write_plan, write_profile
from chainfold.planner.mechanics.analysis import analyze_plan
from chainfold.planner.mechanics.orders import make_schedule
from chainfold.planner.mechanics.profile import HardwareProfile

pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGTERM"), reason="needs POSIX signals")

# weak straps: 0.2 N a wire, a thread-force limit of 4.3 N
WEAK = HardwareProfile().with_(name="weak straps", sma_force_n=0.2)
FOLDS = "LL" + "RL" * 10  # a horizontal strip of 21 triangles under the top fold
ORDERS = ("bottom-to-top", "top-to-bottom")


def _scheduled(order: str):
    plan = make_plan([FOLDS])
    return dataclasses.replace(plan, schedule=make_schedule(plan, WEAK, order))


def test_exactly_one_of_the_two_orders_is_feasible():
    assert sorted(analyze_plan(_scheduled(o), WEAK).feasible for o in ORDERS) == [False, True]


@pytest.mark.parametrize("order", ORDERS)
def test_what_the_statics_refuse_stalls_on_the_virtual_chain(tmp_path, order):
    plan = _scheduled(order)
    feasible = analyze_plan(plan, WEAK).feasible
    write_plan(plan, tmp_path / "plan.json")
    write_profile(WEAK, tmp_path / "weak.json")
    options = ("--particles", str(len(FOLDS)), "--profile", str(tmp_path / "weak.json"))
    with virtual_chain(tmp_path, *options, "--speed", "max") as (pty, state_file):
        result = device(
            pty, "--profile", str(tmp_path / "weak.json"), "fold", str(tmp_path / "plan.json")
        )
        truth = read_state(state_file)
    assert truth["motor"] == "off" and truth["bus"] == "data"
    assert "Traceback" not in result.stderr
    if feasible:
        assert result.returncode == 0, result.stderr
        assert truth["chains"][0]["particles"] == list(FOLDS)
    else:
        assert result.returncode == 3, result.stderr
        assert "(STALL): a strap did not unlock" in result.stderr
        # the runs before the one that stalled folded, in the schedule's order, each as
        # planned; that run and the later ones folded nothing
        folded = truth["chains"][0]["particles"]
        runs = [[i for _, i in run.particles] for run in plan.effective_schedule()]
        done = next(k for k, run in enumerate(runs) if any(folded[i] == "S" for i in run))
        expected = ["S"] * len(FOLDS)
        for run in runs[:done]:
            for i in run:
                expected[i] = FOLDS[i]
        assert folded == expected and done < len(runs)
