"""The Examples in the hardware package's docstrings run, so they stay true."""

from __future__ import annotations

import pytest
from support.doctests import check_examples, module_names

import chainfold.hardware


@pytest.mark.parametrize("name", module_names(chainfold.hardware))
def test_docstring_examples(name):
    check_examples(name)
