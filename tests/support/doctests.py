"""The Examples in a package's docstrings, run as tests so that what they show stays true."""

from __future__ import annotations

import doctest
import importlib
import pkgutil
from types import ModuleType


def module_names(package: ModuleType) -> list[str]:
    """The dotted names of every module below ``package``, sorted (the test ids)."""
    prefix = package.__name__ + "."
    return sorted(info.name for info in pkgutil.walk_packages(package.__path__, prefix))


def check_examples(name: str) -> None:
    """Run the docstring Examples of module ``name``; fail naming how many disagree."""
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0, f"{result.failed} docstring example(s) of {name} failed"
