"""planner.limits: named limits, their overrides, and the cost estimates the planner checks."""

from __future__ import annotations

import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from chainfold.planner import limits
from chainfold.planner.display.single_chain import single_chain_plan
from chainfold.planner.display.stages import ChainCurve, plan_chains
from chainfold.planner.errors import InputError
from chainfold.planner.lattice.grid import Lattice
from chainfold.planner.lattice.walk import curve_cells, plan_curve
from chainfold.planner.plan_model import CELLS_PER_DESCENT, DisplaySettings

H = np.sqrt(3) / 2  # row height for l = 1


def test_every_limit_has_a_unit_a_name_and_an_environment_variable():
    keys = [limit.key for limit in limits.ALL_LIMITS]
    assert len(set(keys)) == len(keys)
    for limit in limits.ALL_LIMITS:
        assert limit.default > 0 and limit.unit and limit.about
        assert limit.env == "CHAINFOLD_MAX_" + limit.key.upper()


def test_the_message_names_the_limit_its_unit_and_its_variable():
    with pytest.raises(limits.LimitError) as caught:
        limits.PARTICLES.check(25_000, "each chain")
    text = str(caught.value)
    assert text == (
        "each chain needs 25,000 particles: over the limit of 20,000 particles "
        "(particles per chain; CHAINFOLD_MAX_PARTICLES changes it)"
    )
    limits.PARTICLES.check(20_000, "each chain")  # at the limit: fine


def test_an_overflowed_amount_is_over_every_limit():
    for amount in (np.inf, np.nan):
        with pytest.raises(limits.LimitError, match="needs more lattice cells"):
            limits.CURVE_CELLS.check(amount, "the curve")


def test_an_environment_variable_changes_a_limit(monkeypatch):
    monkeypatch.setenv("CHAINFOLD_MAX_PARTICLES", "30000")
    limits.PARTICLES.check(25_000, "each chain")
    monkeypatch.setenv("CHAINFOLD_MAX_PARTICLES", "100")
    with pytest.raises(limits.LimitError, match="limit of 100 particles"):
        DisplaySettings(particles_per_chain=160)


@pytest.mark.parametrize("text", ["nan", "0", "-5", "abc", "inf"])
def test_a_bad_override_is_refused_never_switching_the_limit_off(monkeypatch, text):
    monkeypatch.setenv("CHAINFOLD_MAX_CHAINS", text)
    with pytest.raises(InputError, match="CHAINFOLD_MAX_CHAINS.*positive, finite number"):
        DisplaySettings()


@pytest.mark.parametrize(
    ("changes", "limit"),
    [
        (dict(chains=100_000), "chains per display"),
        (dict(particles_per_chain=10_000_000), "particles per chain"),
        (dict(chains=512, particles_per_chain=1000), "chains x particles per display"),
        (dict(chains=4000, particles_per_chain=20, height=30_000), "lattice cells per display"),
    ],
)
def test_display_settings_refuse_a_display_past_a_limit(changes, limit):
    with pytest.raises(limits.LimitError, match=limit):
        DisplaySettings(**changes)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        (dict(edge_length=1e-6), "edge length 1e-06 mm is outside 2 to 1000 mm"),
        (dict(edge_length=1e6), "edge length 1000000.0 mm is outside"),
        (dict(height=1e12), "height 1000000000000.0 mm is outside 1 to 100000 mm"),
        (dict(height=1e-12), "height 1e-12 mm is outside"),
        (dict(pitch=1e-7), "pitch 1e-07 mm is outside 1 to 10000 mm"),
        (dict(particle_mass_g=1e30), "particle mass 1e+30 g is outside 0.01 to 1000 g"),
        (dict(standoff=-1.0), "standoff -1.0 mm is outside"),
        (dict(edge_length=float("nan")), "edge length nan mm is outside"),
    ],
)
def test_display_settings_refuse_what_no_display_can_be(changes, message):
    with pytest.raises(InputError, match=re.escape(message)):
        DisplaySettings(**changes)


def test_a_real_display_is_far_below_every_limit():
    for settings in (
        DisplaySettings(),
        DisplaySettings(chains=64, pitch=4, edge_length=4, particles_per_chain=600, height=280),
        DisplaySettings(chains=512, particles_per_chain=160),
    ):
        assert settings.cells_per_chain() * settings.chains < limits.DISPLAY_CELLS.default / 10


def test_cells_per_chain_counts_a_straight_descent_by_hand():
    # 300 mm at l = 10 is 30 l; 162 particles of extension at 0.5 l each is 81 l.
    s = DisplaySettings()
    assert s.cells_per_chain() == pytest.approx((30 + 81) * 4 / np.sqrt(3))
    assert pytest.approx(2 / (np.sqrt(3) / 2)) == CELLS_PER_DESCENT


@given(
    st.lists(
        st.tuples(st.floats(0.3, 20), st.floats(-20, -0.3)),
        min_size=1,
        max_size=8,
    )
)
def test_the_estimate_bounds_the_walk(tail):
    points = np.array([(1.0, 0.0), *tail])
    estimate = curve_cells(points, 1.0)
    lattice = Lattice.from_start(points[0], 1.0)
    floors = np.floor(lattice.to_lattice(points))
    exact = np.abs(np.diff(floors, axis=0)).sum()
    segments = len(points) - 1
    assert exact - 3 * segments <= estimate <= exact + 3 * segments


def test_a_straight_drop_estimates_its_cells_by_hand():
    # Down 10 rows of l = 1: j grows by 10, i by 5 (slanting lines), k by 5: 20 cells.
    points = np.array([[0.5, 0.0], [0.5, -10 * H]])
    assert curve_cells(points, 1.0) == pytest.approx(20.0)
    assert len(plan_curve(points, 1.0)) <= 21


def test_a_curve_past_the_cell_limit_is_refused_before_the_walk():
    with pytest.raises(limits.LimitError, match="lattice cells per curve"):
        plan_curve([[5, 0], [5, -1e7]], 10)
    with pytest.raises(limits.LimitError, match="largest coordinate or length"):
        plan_curve([[5, 0], [5, -1e308]], 10)
    # within the coordinate limit, an overflow-free estimate still refuses a tiny edge
    with pytest.raises(limits.LimitError, match="about 2.31e\\+17 lattice cells"):
        plan_curve([[5, 0], [5, -1e8]], 1e-9)


def test_a_single_chain_past_the_particle_limit_is_refused(monkeypatch):
    monkeypatch.setenv("CHAINFOLD_MAX_PARTICLES", "10")
    with pytest.raises(limits.LimitError, match="particles per chain"):
        single_chain_plan([[5, 0], [5, -20 * 8.66]], 10)


def test_plan_chains_sums_the_cells_of_all_curves(monkeypatch):
    settings = DisplaySettings(chains=3, particles_per_chain=10, height=100)
    deep = np.array([[settings.start_point[0], 0.0], [settings.start_point[0], -3000.0]])
    curves = [ChainCurve(j, float(x), deep) for j, x in enumerate(settings.chain_x())]
    one = curve_cells(deep, settings.edge_length) + settings.extension_cells()
    monkeypatch.setenv("CHAINFOLD_MAX_DISPLAY_CELLS", str(int(2.5 * one)))
    with pytest.raises(limits.LimitError, match="the 3 chains' curves.*per display"):
        plan_chains(curves, settings)
    monkeypatch.setenv("CHAINFOLD_MAX_DISPLAY_CELLS", str(int(3.5 * one)))
    assert len(plan_chains(curves, settings).chains) == 3


def test_docs_limits_lists_every_limit_with_its_default():
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "docs" / "limits.md").read_text()
    for limit in limits.ALL_LIMITS:
        assert f"`{limit.env}`" in text, limit.env


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("particle_mass_g", 1e30, "particle mass 1e+30 g is outside"),
        ("sma_voltage_v", 40.0, "bus voltage 40.0 V is outside 1 to 28 V"),
        ("max_power_on_ms", 1e300, "power-on limit 1e+300 ms is outside"),
        ("counts_per_particle", 1e300, "counts per particle 1e+300 is outside"),
    ],
)
def test_a_hardware_profile_outside_physics_is_refused(field, value, message):
    from chainfold.planner.mechanics.profile import HardwareProfile

    with pytest.raises(InputError, match=re.escape(message)):
        HardwareProfile.from_dict({field: value})
