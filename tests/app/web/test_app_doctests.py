"""The Examples in the web app's docstrings run, so the wording they show stays true."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import chainfold.app.web


def _modules():
    for info in pkgutil.walk_packages(chainfold.app.web.__path__, "chainfold.app.web."):
        yield info.name


@pytest.mark.parametrize("name", sorted(_modules()))
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0, f"{result.failed} docstring example(s) of {name} failed"
