"""The numbers in the docstrings' examples are regression values: run them."""

import doctest
import importlib
import pkgutil

import pytest

import dynval

MODULES = sorted(m.name for m in pkgutil.walk_packages(dynval.__path__, "dynval.") if m.name != "dynval.__main__")


@pytest.mark.parametrize("name", ["dynval"] + MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0
