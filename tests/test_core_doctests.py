"""The runnable examples in the core library's docstrings."""

import doctest
import importlib

import pytest

MODULES = ["validation", "config", "atomic", "geometry", "features", "gp", "prediction", "geogp", "baselines",
           "skills", "metrics", "checkpoint", "data", "rollout", "space_corpus", "open_set", "_lazy",
           "mll"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    mod = importlib.import_module(f"p2a.{name}")
    result = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0
