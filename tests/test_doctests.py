"""The runnable examples in every p2a module's docstrings, found by walking the package.

Each module with examples is its own test and must run at least one; a module with none is
not a passing test but a name in :data:`WITHOUT_EXAMPLES`, which must stay true."""

import doctest
import importlib
import pkgutil

import pytest

import p2a

FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE

# Modules with no runnable example (data folders, packages that only re-export, app code
# whose examples would be whole simulations).
WITHOUT_EXAMPLES = {
    "p2a._calibration", "p2a._open_set", "p2a.bench", "p2a.bench.runner", "p2a.bench.simulation",
    "p2a.bench.sweeps",
    "p2a.checkpoint", "p2a.gui", "p2a.sim.takeover.report",
}


def _modules() -> list[str]:
    return sorted(m.name for m in pkgutil.walk_packages(p2a.__path__, "p2a."))


MODULES = _modules()


def _run(name: str) -> doctest.TestResults:
    mod = importlib.import_module(name)
    return doctest.testmod(mod, optionflags=FLAGS)


@pytest.mark.parametrize("name", [m for m in MODULES if m not in WITHOUT_EXAMPLES])
def test_docstring_examples(name):
    result = _run(name)
    assert result.attempted > 0, (f"{name} has no runnable docstring example: give it one, or "
                                  "name it in WITHOUT_EXAMPLES (tests/test_doctests.py)")
    assert result.failed == 0


def test_modules_listed_without_examples_have_none():
    """The list names real modules with nothing to run: a module that gains examples leaves it."""
    assert WITHOUT_EXAMPLES <= set(MODULES)
    for name in sorted(WITHOUT_EXAMPLES):
        assert _run(name).attempted == 0, f"{name} has examples now: take it off WITHOUT_EXAMPLES"


def test_the_walk_reaches_every_subpackage():
    run = set(MODULES) - WITHOUT_EXAMPLES
    assert {"p2a.model.geogp", "p2a.uncertainty", "p2a.gp.experts", "p2a.skills.index",
            "p2a.sim.physics.world",
            "p2a.gui.app", "p2a.gui.config", "p2a.gui.session", "p2a.gui.stroke",
            "p2a.bench.cases", "p2a.bench.distractors", "p2a.predictors.dmp", "p2a.datasets.lasa",
            "p2a.bench.long_demo", "p2a.bench.method", "p2a.bench.mid_skill",
            "p2a.bench.reliability", "p2a.bench.repeats", "p2a.bench.summary"} <= run
