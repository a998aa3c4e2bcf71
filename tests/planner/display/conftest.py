"""Fixtures of the display planner's tests."""

from __future__ import annotations

import pytest

from chainfold.planner.plan_model import DisplaySettings


@pytest.fixture
def settings() -> DisplaySettings:
    """3 chains 20 mm apart, l = 10 mm (S0 = (10, 0)), H = 100 mm, N = 80."""
    return DisplaySettings(
        chains=3, pitch=20.0, edge_length=10.0, height=100.0, particles_per_chain=80
    )
