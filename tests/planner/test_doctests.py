"""The Examples in the planner's docstrings run, so they stay true."""

from __future__ import annotations

import pytest
from support.doctests import check_examples, module_names

import chainfold.planner


@pytest.mark.parametrize("name", module_names(chainfold.planner))
def test_docstring_examples(name):
    check_examples(name)
