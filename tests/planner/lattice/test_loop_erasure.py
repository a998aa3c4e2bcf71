"""Loop erasure of the walk against the rule applied literally (docs/planning.md "The walk")."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from chainfold.planner.lattice.walk import _loop_erase


def literal_loop_erasure(sequence):
    """Indices kept when every revisit of a held cell drops all held after it."""
    held, kept = [], []
    for t, cell in enumerate(sequence):
        if cell in held:
            q = held.index(cell)
            del held[q + 1 :], kept[q + 1 :]
        else:
            held.append(cell)
            kept.append(t)
    return kept


def as_states(sequence):
    seq = np.asarray(sequence, dtype=np.int64)
    return np.stack([seq, np.zeros_like(seq), seq], axis=1)  # valid down cells (a, 0, a)


@given(st.lists(st.integers(0, 9), min_size=1, max_size=120))
def test_matches_the_literal_rule(sequence):
    assert _loop_erase(as_states(sequence)).tolist() == literal_loop_erasure(sequence)


def test_hand_worked_sequences():
    # A B A -> the dip into B is dropped, A keeps its first entry (index 0).
    assert _loop_erase(as_states([0, 1, 0, 2])).tolist() == [0, 3]
    # A B C B D: back to B at 3 drops C; D follows B.
    assert _loop_erase(as_states([0, 1, 2, 1, 3])).tolist() == [0, 1, 4]
    # A B C A B: returning to A drops B and C; B is then entered anew at 4.
    assert _loop_erase(as_states([0, 1, 2, 0, 1])).tolist() == [0, 4]
    # no repeats: everything held
    assert _loop_erase(as_states([0, 1, 2, 3])).tolist() == [0, 1, 2, 3]
