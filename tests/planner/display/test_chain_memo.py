"""The per-chain memo of plan_chains: one computation per object and key, bounded."""

from __future__ import annotations

import numpy as np

from chainfold.planner.display.chain_memo import ChainMemo
from chainfold.planner.display.chain_plans import ChainCurve, plan_chains
from chainfold.planner.plan_model import DisplaySettings


def test_a_value_is_made_once_per_object_and_key():
    memo, calls = ChainMemo(size=8), []
    a = ChainCurve(0, 0.0, np.array([[10.0, 0], [10, -50]]))
    b = ChainCurve(0, 0.0, np.array([[10.0, 0], [10, -50]]))  # equal, but another object
    assert memo.get(a, "k", lambda: calls.append("a") or 1) == 1
    assert memo.get(a, "k", lambda: calls.append("a again") or 2) == 1
    assert memo.get(b, "k", lambda: calls.append("b") or 3) == 3
    assert memo.get(a, "other", lambda: calls.append("a other") or 4) == 4
    assert calls == ["a", "b", "a other"]


def test_the_memo_forgets_the_least_recently_used():
    memo = ChainMemo(size=2)
    items = [object() for _ in range(3)]
    for n, item in enumerate(items):
        memo.get(item, "k", lambda n=n: n)
    assert memo.get(items[0], "k", lambda: "made again") == "made again"
    assert memo.get(items[2], "k", lambda: "made again") == 2


def test_replanning_with_another_n_gives_the_plan_planned_afresh():
    curve = np.array([[10, 0], [10, -20], [60, -20], [60, -21], [10, -21], [10, -100]], float)
    item = ChainCurve(0, 0.0, curve)
    first = plan_chains([item], DisplaySettings(chains=1, height=100.0, particles_per_chain=80))
    again = plan_chains([item], DisplaySettings(chains=1, height=100.0, particles_per_chain=90))
    fresh = plan_chains(
        [ChainCurve(0, 0.0, curve.copy())],
        DisplaySettings(chains=1, height=100.0, particles_per_chain=90),
    )
    assert first.chains[0].fidelity == again.chains[0].fidelity
    assert again.chains[0].folds == fresh.chains[0].folds
    assert again.chains[0].fidelity == fresh.chains[0].fidelity
