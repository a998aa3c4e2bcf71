"""Fixtures of the planner's tests shared by its folders (files/, display/)."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def house_ifc_path(tmp_path_factory):
    """The two-storey IFC4 house of built_models, written once per session (about 2.5 MB)."""
    pytest.importorskip("ifcopenshell")
    from support.built_models import house_ifc

    return house_ifc(tmp_path_factory.mktemp("house") / "house.ifc")
