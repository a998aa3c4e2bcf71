"""Statics: thread force by virtual work, by hand, against the issue's independent
figures, and against a finite difference of the potential energy."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from support.mech_helpers import S0, L, W, display_plan

from chainfold.planner.lattice.kinematics import forward
from chainfold.planner.mechanics.analysis import analyze_plan
from chainfold.planner.mechanics.chain_frames import bracket, fold_signs
from chainfold.planner.mechanics.paper_model import cantilever_thread_force_n
from chainfold.planner.mechanics.statics import (
    candidate_forces,
    group_forces,
    hold_forces,
    swing_angles,
)
from chainfold.planner.plan_model import MotorRun

B0, R0 = bracket(S0, L)
PHI = swing_angles()
COS30 = np.sqrt(3) / 2


def _weights(folds: str, folder_weighs: bool = True) -> np.ndarray:
    weight = np.full(len(folds), W)
    if not folder_weighs:
        weight[0] = 0.0
    return weight


def _fold_first(folds: str, folder_weighs: bool = True, plumb: bool = True) -> np.ndarray:
    """(P,) F_w of folding particle 0 first, everything below it straight."""
    sign = fold_signs(folds)
    straight = np.zeros(len(folds), bool)
    weight = _weights(folds, folder_weighs)
    return group_forces(sign, weight, straight, [0], L, B0, R0, plumb=plumb)[0]


# --- an independent model: the contract's kinematics particle by particle, energy by
# finite differences ------------------------------------------------------------------


def _rot(vector: np.ndarray, deg: float) -> np.ndarray:
    a = np.radians(deg)
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]) @ vector


def _pose(folds: str, phi_deg: np.ndarray, plumb: bool) -> list[np.ndarray]:
    """Every particle's corners [A, B, B', A'], one particle at a time (CONTRACT 'S', 'L', 'R')."""
    a, b = S0 + [L / 2, 0.0], S0 - [L / 2, 0.0]
    quads = []
    for fold, deg in zip(folds, phi_deg, strict=True):
        w = _rot(a - b, -90.0) / L
        if fold == "S" or deg == 0.0:
            drop = np.array([0.0, -L]) if plumb else L * w
            a2, b2 = a + drop, b + drop
        elif fold == "L":
            b2 = b + _rot(L * w, deg / 2)
            a2 = b2 + _rot(a - b, deg)
        else:
            a2 = a + _rot(L * w, -deg / 2)
            b2 = a2 + _rot(b - a, -deg)
        quads.append(np.array([a, b, b2, a2]))
        a, b = a2, b2
    return quads


def _centroid(quad: np.ndarray, straight: bool) -> np.ndarray:
    """The plate's area centroid; a straight particle's parallelogram has it at its
    vertex mean (also when it is seen edge-on, a rung turned vertical mid-swing)."""
    if straight:
        return quad.mean(axis=0)
    x, y = quad[:, 0], quad[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    cross = x * y1 - x1 * y
    return np.array([((x + x1) * cross).sum(), ((y + y1) * cross).sum()]) / (3 * cross.sum())


def _energy(folds, weight, folded, folders, rad, plumb, tail=0.0) -> float:
    phi = np.where(folded, 60.0, 0.0)
    phi[list(folders)] = np.degrees(rad)
    phi[np.array(list(folds)) == "S"] = 0.0
    quads = _pose(folds, phi, plumb)
    parts = zip(weight, quads, phi == 0.0, strict=True)
    end = (quads[-1][2] + quads[-1][3]) / 2  # the tail hangs from the last rung's middle
    return float(sum(w * _centroid(q, straight)[1] for w, q, straight in parts)) + tail * end[1]


def _finite_difference(
    folds, weight, folded, folders, plumb, step=1e-6, tail=0.0, band=0.0
) -> np.ndarray:
    """(P,) F_w = max(0, dE/dphi / (m l cos(phi/2)) + band), dE/dphi by central differences."""
    out = []
    for rad in PHI:
        up = _energy(folds, weight, folded, folders, rad + step, plumb, tail)
        down = _energy(folds, weight, folded, folders, rad - step, plumb, tail)
        rate = len(folders) * L * np.cos(rad / 2)
        out.append(max(0.0, (up - down) / (2 * step) / rate + band))
    return np.array(out)


# --- hand cases ---------------------------------------------------------------------


def test_one_plumb_square_below_the_top_fold_by_hand():
    # 'R' at the bracket, r = (l, 0), a weightless folder. The square below hangs from the
    # exit rung (A', B') with its centroid at B' + r'/2 + (0, -l/2), r' = r e^{-i phi}.
    # dE/dphi = W Im(r c_R') + (-1) W Re(r')/2 with c_R' = (-i/2) e^{-i(phi/2 + 90)}
    # + i e^{-i phi}: W l (sin(phi/2)/2 + cos phi) - W l cos(phi)/2. Over the take-up
    # rate l cos(phi/2): F_w = W (sin(phi/2) + cos phi) / (2 cos(phi/2)), peak 0.026 N.
    expected = W * (np.sin(PHI / 2) + np.cos(PHI)) / (2 * np.cos(PHI / 2))
    force = _fold_first("RS", folder_weighs=False)
    np.testing.assert_allclose(force, expected, rtol=1e-12)
    assert force.max() == pytest.approx(0.026, abs=5e-4)  # the independent figure


def test_ten_plumb_squares_weigh_ten_times_one():
    # plumb squares stack straight down: the same u, the same lift, ten times the weight
    force = _fold_first("R" + "S" * 10, folder_weighs=False)
    np.testing.assert_allclose(force, 10 * _fold_first("RS", folder_weighs=False), rtol=1e-12)
    assert force.max() == pytest.approx(0.26, abs=5e-3)


def test_the_folding_particle_counts_its_own_weight():
    own = _fold_first("RS") - _fold_first("RS", folder_weighs=False)
    assert own.max() > 0.005
    assert _fold_first("RS").max() == pytest.approx(0.0359, abs=1e-4)


def test_left_fold_mirrors_the_right():
    np.testing.assert_allclose(_fold_first("LS"), _fold_first("RS"), rtol=1e-12)


def test_rigid_squares_reproduce_the_independent_figures():
    # the re-computation on today's rigid geometry, by virtual work, weightless folder
    one = _fold_first("RS", folder_weighs=False, plumb=False)
    ten = _fold_first("R" + "S" * 10, folder_weighs=False, plumb=False)
    assert one.max() == pytest.approx(0.0475, abs=5e-4)
    assert ten.max() == pytest.approx(2.46, abs=0.01)
    with_folder = _fold_first("R" + "S" * 10, plumb=False)
    assert with_folder[0] == pytest.approx(0.23, abs=0.005)  # the folder's own weight counted


def test_a_lone_weightless_fold_needs_nothing():
    assert np.all(_fold_first("L", folder_weighs=False) == 0.0)


def _strip(pairs: int) -> str:
    """Particle 0 folds down under the bracket, then a horizontal strip runs to +u.

    'L' at (A, B) = ((15, 0), (5, 0)) leaves the rung ((15, 0), (10, -h)); then 'L'
    gives the triangle (15, 0), (10, -h), (20, -h) and 'R' the triangle (15, 0),
    (20, -h), (25, 0), and so on: particle k >= 1 has its centroid at u = 10 + 5 k.
    """
    return "LL" + "RL" * pairs


def test_paper_cantilever_by_virtual_work():
    # Holding particle 0 at 60 degrees with the n-particle strip below (weightless folder):
    # the exit rung's end B' = (10, -h) moves by Im(r c_L') = l/4 per radian, the strip
    # turns about B' with moment W sum_k 5k = W l n (n + 1) / 4, so
    # dE/dphi = W l (n/4 + n (n + 1)/4) and F_w = W n (n + 2) / (4 cos 30): 22.47 N for
    # n = 41, against the paper's lever N^2 W / 4 = 18.55 N (n (n - 1) W / 4 = 18.1 N
    # about the corner, the figures).
    folds = _strip(20)
    n = len(folds) - 1
    weight = _weights(folds, folder_weighs=False)
    hold = hold_forces(fold_signs(folds), weight, L, B0, R0)
    assert hold[0] == pytest.approx(n * (n + 2) * W / (4 * COS30), rel=1e-12)
    assert hold[0] == pytest.approx(22.4, abs=0.1)
    assert cantilever_thread_force_n(n, W) < hold[0]


def test_paper_cantilever_while_the_top_particle_folds():
    folds = _strip(20)
    analysis = analyze_plan(display_plan(folds), order="bottom-to-top")
    chain = analysis.chains[0]
    assert chain.peak_run == len(folds) - 1
    assert chain.peak_particle == 0
    assert chain.peak_force_n == pytest.approx(22.47, abs=0.02)


# --- properties ---------------------------------------------------------------------


@st.composite
def chain_states(draw):
    folds = draw(st.lists(st.sampled_from("LRS"), min_size=2, max_size=12))
    if all(f == "S" for f in folds):
        folds[0] = "L"
    foldable = [k for k, f in enumerate(folds) if f != "S"]
    folders = sorted(draw(st.sets(st.sampled_from(foldable), min_size=1, max_size=3)))
    folded = np.array(
        [f != "S" and k not in folders and draw(st.booleans()) for k, f in enumerate(folds)]
    )
    size = len(folds)
    weight = np.array(draw(st.lists(st.floats(0.01, 0.1), min_size=size, max_size=size)))
    return "".join(folds), folded, folders, weight


@settings(max_examples=60, deadline=None)
@given(chain_states(), st.booleans())
def test_virtual_work_is_the_derivative_of_the_potential_energy(state, plumb):
    folds, folded, folders, weight = state
    force = group_forces(fold_signs(folds), weight, folded, folders, L, B0, R0, plumb=plumb)
    expected = _finite_difference(folds, weight, folded, folders, plumb)
    for slot in force:  # one thread: every folder of the chain carries the same tension
        np.testing.assert_allclose(slot, expected, atol=1e-7)


@settings(max_examples=40, deadline=None)
@given(chain_states(), st.floats(0.0, 0.3), st.floats(0.0, 0.2))
def test_a_tail_weight_and_rubber_bands_by_virtual_work(state, tail, band):
    # the paper's 16 g tail is 0.157 N; a band adds its opening force to the thread's
    folds, folded, folders, weight = state
    force = group_forces(
        fold_signs(folds), weight, folded, folders, L, B0, R0, tail_n=tail, band_n=band
    )
    expected = _finite_difference(folds, weight, folded, folders, True, tail=tail, band=band)
    np.testing.assert_allclose(force[0], expected, atol=1e-7)


@settings(max_examples=30, deadline=None)
@given(chain_states())
def test_the_independent_pose_is_the_contract_kinematics(state):
    folds, folded, folders, _ = state
    phi = np.where(folded, 60.0, 0.0)
    phi[folders] = 25.0
    phi[np.array(list(folds)) == "S"] = 0.0
    mine = np.array(_pose(folds, phi, plumb=True))
    # an 'L' or 'R' not folded yet is a straight particle: it hangs as an 'S' does
    shape = tuple(f if p > 0 else "S" for f, p in zip(folds, phi, strict=True))
    np.testing.assert_allclose(mine, forward(shape, L, S0, phi=phi).quads, atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(chain_states(), st.booleans())
def test_candidate_forces_match_single_groups_whatever_the_candidates_own_state(state, plumb):
    folds, folded, _, weight = state
    sign = fold_signs(folds)
    extra = {"plumb": plumb, "tail_n": 0.157, "band_n": 0.05}  # the paper's 16 g tail
    every = candidate_forces(sign, weight, folded, L, B0, R0, **extra)
    for k in np.flatnonzero(sign):
        before = folded.copy()
        before[k] = False
        single = group_forces(sign, weight, before, [k], L, B0, R0, **extra)[0]
        np.testing.assert_allclose(every[k], single, atol=1e-12)
    assert np.all(every[sign == 0] == 0)


def test_batched_run_counts_the_lower_folder_as_it_swings():
    # Folders 0 and 2 of "LSLSSS" fold together at one angle on one thread.
    folds = "LSLSSS"
    weight = np.full(len(folds), W)
    folded = np.zeros(len(folds), bool)
    force = group_forces(fold_signs(folds), weight, folded, [0, 2], L, B0, R0)
    np.testing.assert_allclose(
        force[0], _finite_difference(folds, weight, folded, [0, 2], True), atol=1e-7
    )
    np.testing.assert_array_equal(force[0], force[1])
    alone = group_forces(fold_signs(folds), weight, folded, [0], L, B0, R0)
    assert not np.allclose(force[0], alone[0])


def test_hanging_spares_weigh_far_less_than_a_rigid_arm():
    # a slanted rung after a fold: a rigid arm of 30 squares sticks out sideways,
    # hanging squares pull straight down
    folds = "LL" + "S" * 30
    hanging = _fold_first(folds).max()
    rigid = _fold_first(folds, plumb=False).max()
    assert rigid > 20 * hanging


def test_run_forces_follow_the_schedule():
    # Folding particle 1 before particle 0 changes particle 0's load.
    plan = display_plan("LLS")
    first = analyze_plan(plan, schedule=(MotorRun(((0, 1),)), MotorRun(((0, 0),))))
    second = analyze_plan(plan, schedule=(MotorRun(((0, 0),)), MotorRun(((0, 1),))))
    assert first.chains[0].step_force_n[1] != pytest.approx(second.chains[0].step_force_n[0])
    assert first.order == "given"


def test_heavier_particles_need_proportionally_more_force():
    light = analyze_plan(display_plan("LRLLS", mass_g=4.5), order="bottom-to-top")
    heavy = analyze_plan(display_plan("LRLLS", mass_g=9.0), order="bottom-to-top")
    np.testing.assert_allclose(heavy.step_forces, 2 * light.step_forces, rtol=1e-12)


@pytest.mark.parametrize("plumb", [True, False])
def test_an_l_and_an_r_folding_together_match_the_potential_energy(plumb):
    # one run folds 'L' and 'R' particles of one chain at one angle
    folds, folders = "SLRLS", [1, 2]
    weight = np.full(len(folds), 0.05)
    folded = np.array([False, False, False, True, False])
    force = group_forces(fold_signs(folds), weight, folded, folders, L, B0, R0, plumb=plumb)
    expected = _finite_difference(folds, weight, folded, folders, plumb)
    for slot in force:
        np.testing.assert_allclose(slot, expected, atol=1e-7)


@settings(max_examples=25, deadline=None)
@given(
    folds=st.text(alphabet="LRS", min_size=4, max_size=9),
    seed=st.integers(0, 2**16),
)
def test_each_folders_work_at_its_own_angle_is_the_energy_derivative(folds, seed):
    # folders at different angles (the minimum-energy path's states), against a finite
    # difference of the virtual chain's own potential energy (an independent pose)
    from chainfold.hardware.sim.mechanics import ChainMechanics
    from chainfold.planner.mechanics.profile import HardwareProfile
    from chainfold.planner.mechanics.statics import folder_work

    rng = np.random.default_rng(seed)
    sign = fold_signs(folds)
    candidates = np.flatnonzero(sign != 0)
    if len(candidates) < 2:
        return
    chosen = np.sort(rng.choice(candidates, size=min(3, len(candidates)), replace=False))
    rest = [k for k in candidates if k not in chosen]
    folded = np.zeros(len(folds), bool)
    folded[rest[: len(rest) // 2]] = True
    angles = rng.uniform(0.0, np.pi / 3, size=len(chosen))
    weight = np.full(len(folds), W)
    work = folder_work(sign, weight, folded, chosen, angles, B0, R0)
    mech = ChainMechanics(L, HardwareProfile())
    states = ["S" if (not folded[k] or k in chosen) else folds[k] for k in range(len(folds))]
    folders = {int(k): folds[k] for k in chosen}
    base = {int(k): float(a) for k, a in zip(chosen, angles, strict=True)}
    h = 1e-6
    for slot, k in enumerate(chosen):
        up = mech.energy(states, folders, np.zeros(1), {**base, int(k): base[int(k)] + h})
        down = mech.energy(states, folders, np.zeros(1), {**base, int(k): base[int(k)] - h})
        assert work[slot] == pytest.approx(float((up - down)[0]) / (2 * h), abs=1e-6)


def test_the_minimum_energy_path_of_one_folder_is_its_swing():
    # one folder a run: the path is the swing itself, so its peak is the common-angle peak
    from chainfold.planner.mechanics.profile import HardwareProfile
    from chainfold.planner.mechanics.statics import display_mechanics, run_forces, run_loads

    plan = display_plan("RLLRLLSS", "LRLRLRLS")
    mech = display_mechanics(plan, HardwareProfile())
    fold_run = np.array([[0, 1, 2, 3, 4, 5, -1, -1], [5, 4, 3, 2, 1, 0, 6, -1]])
    force, _ = run_forces(mech, fold_run, 7)
    loads = run_loads(mech, fold_run, 7, friction=0.0)
    # without the holds of the shape the two agree exactly; with them the path is higher
    assert np.all(loads.peak_n >= force.max(axis=(-1, -2)) - 1e-12)
    assert np.all(loads.unlock_n <= loads.peak_n + 1e-12)
