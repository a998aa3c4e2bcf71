"""The lattice: coordinates, cells, neighbours and the left/right table."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from chainfold.planner.lattice.grid import (
    DOWN,
    FAMILY_I,
    FAMILY_J,
    FAMILY_K,
    LEFT_RIGHT,
    UP,
    Lattice,
    neighbour,
    orientation,
)

L = 10.0
H = L * np.sqrt(3) / 2
LAT = Lattice.from_start([10.0, 0.0], L)


def test_origin_is_the_rung_end_nearer_the_wall():
    np.testing.assert_allclose(LAT.origin, [5.0, 0.0])
    np.testing.assert_allclose(LAT.start, [10.0, 0.0])


def test_lattice_vertices_by_hand():
    # B + i (l, 0) + j (l/2, -h): (i, j) = (0, 1) -> (5 + 5, -h) = S0 + (0, -h)
    np.testing.assert_allclose(
        LAT.to_uv([[0, 1], [1, 0], [-1, 2]]), [[10, -H], [15, 0], [5, -2 * H]]
    )
    np.testing.assert_allclose(LAT.to_lattice([[10, -H]]), [[0, 1, 1]])


def test_cell_below_the_rung_points_down():
    cell = LAT.cell_of([[10.0, -1.0]])
    np.testing.assert_array_equal(cell, [[0, 0, 0]])
    assert orientation(cell)[0] == DOWN
    np.testing.assert_allclose(LAT.cell_vertices(cell)[0], [[5, 0], [15, 0], [10, -H]])


@given(
    st.floats(-200, 200, allow_nan=False), st.floats(-200, 0, allow_nan=False), st.integers(0, 2)
)
def test_neighbour_across_an_edge_is_mutual_and_shares_two_vertices(u, v, family):
    cell = LAT.cell_of([[u, v]])
    other = neighbour(cell, family)
    np.testing.assert_array_equal(neighbour(other, family), cell)
    assert orientation(other)[0] != orientation(cell)[0]
    a = {tuple(np.round(p, 9)) for p in LAT.cell_vertices(cell)[0]}
    b = {tuple(np.round(p, 9)) for p in LAT.cell_vertices(other)[0]}
    assert len(a & b) == 2


def test_left_right_table_by_hand():
    # Entering the cell below the rung through its top (family j) walking down, the
    # left end is the +u corner (vertex 1 = (a+1, b)); through its slanted i edge from
    # the -u side the upper corner (vertex 0) is on the left.
    assert LEFT_RIGHT[DOWN, FAMILY_J, 0] == 1
    assert LEFT_RIGHT[DOWN, FAMILY_I, 0] == 0
    assert LEFT_RIGHT[DOWN, FAMILY_K, 0] == 2
    # An up cell entered from below (its bottom edge, walking up): left is -u (vertex 1).
    assert LEFT_RIGHT[UP, FAMILY_J, 0] == 1


def test_invalid_cell_id_is_refused():
    with pytest.raises(ValueError, match="invalid lattice cell"):
        orientation([[0, 0, 2]])
