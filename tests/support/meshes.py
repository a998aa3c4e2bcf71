"""The real public models of the tests, and primitives built in a test.

The real models are never copied into the repository: they are found in the folder that
``$CHAINFOLD_MESHES`` names (README.md "Testing" lists each with its source and licence),
through this module only. A test that needs them skips with ``ABSENT`` (or calls
``real_mesh``) when the folder is not there; a test whose source names ``MESHES`` is in
the slow tier (tests/conftest.py).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

from chainfold.assets import real_model_names, real_models_absent_reason, real_models_dir

#: The folder of the real models, or a path that does not exist when it is not set.
MESHES = real_models_dir() or Path("absent-real-models")
#: The real models' file names (empty when the folder is absent).
REAL_MESHES = real_model_names()
#: The reason a test that needs them skips.
ABSENT = real_models_absent_reason()


def real_mesh(name: str) -> Path:
    """The path of the real model ``name``, or a skip saying why it is absent."""
    folder = real_models_dir()
    if folder is None:
        pytest.skip(real_models_absent_reason())
    path = folder / name
    if not path.exists():
        pytest.skip(f"real model {name} is not in {folder}")
    return path


def box(lower, upper) -> trimesh.Trimesh:
    """An axis-aligned box from corner ``lower`` to corner ``upper`` (display frame, mm)."""
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    mesh = trimesh.creation.box(extents=upper - lower)
    mesh.apply_translation((lower + upper) / 2)
    return mesh
