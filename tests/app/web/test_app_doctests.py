"""The Examples in the web app's docstrings run, so the wording they show stays true."""

from __future__ import annotations

import pytest
from support.doctests import check_examples, module_names

import chainfold.app.web


@pytest.mark.parametrize("name", module_names(chainfold.app.web))
def test_docstring_examples(name):
    check_examples(name)
