"""The user's placement adjustment: Euler angles and the matrix about the model's centre."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from chainfold.planner.display.adjust import (
    Adjust,
    adjust_matrix,
    euler_deg_from_matrix,
    rotation_from_euler_deg,
)
from chainfold.planner.errors import InputError


def test_quarter_turn_about_z_about_the_centre():
    # Turning (11, 0, 0) by 90 deg about Z through the centre (10, 0, 0) gives (10, 1, 0);
    # the offset then moves it by (0, 0, 5).
    m = adjust_matrix(Adjust(offset=(0, 0, 5), rotation_deg=(0, 0, 90)), [10.0, 0.0, 0.0])
    assert (m @ [11.0, 0.0, 0.0, 1.0])[:3] == pytest.approx([10.0, 1.0, 5.0])
    assert (m @ [10.0, 0.0, 0.0, 1.0])[:3] == pytest.approx([10.0, 0.0, 5.0])


def test_scale_about_the_centre():
    m = adjust_matrix(Adjust(scale=2.0), [1.0, 1.0, 1.0])
    assert (m @ [2.0, 1.0, 1.0, 1.0])[:3] == pytest.approx([3.0, 1.0, 1.0])


@given(st.tuples(st.floats(-179, 179), st.floats(-89, 89), st.floats(-179, 179)))
def test_euler_round_trip(angles):
    back = euler_deg_from_matrix(rotation_from_euler_deg(angles))
    assert np.allclose(rotation_from_euler_deg(back), rotation_from_euler_deg(angles), atol=1e-9)


def test_bad_adjustments():
    with pytest.raises(InputError, match="scale must be"):
        Adjust(scale=0.0)
    with pytest.raises(InputError, match="three finite"):
        Adjust(offset=(1.0, float("nan"), 0.0))
