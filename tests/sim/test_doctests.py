"""The runnable examples in the p2a.sim docstrings."""

import doctest
import importlib

import pytest

MODULES = ["pybullet_adapter", "panda", "controller", "whiteboard", "reference", "teleop",
           "link", "reach", "outcome", "settings", "setup", "continuation", "report", "passive",
           "active", "gate", "remote", "spatial",
           "world", "world_config", "render", "scenarios", "timing", "__init__"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    mod = importlib.import_module("p2a.sim" if name == "__init__" else f"p2a.sim.{name}")
    result = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0
