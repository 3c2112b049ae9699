"""The takeover scenarios by name: every :class:`~p2a.sim.scenarios.base.Scenario` registered.

The built-in ones are the modules of this package (:mod:`~p2a.sim.scenarios.passive`,
:mod:`~p2a.sim.scenarios.active`, :mod:`~p2a.sim.scenarios.spatial`), found and imported
here, so a scenario added as a module of this package is known without touching any other
file; one defined elsewhere is known once its module has called
:func:`~p2a.sim.scenarios.base.register`.

Example:
    >>> sorted(scenarios())[:3], get("active").summary.split(";")[0]
    (['active', 'passive', 'spatial'], 'the operator drags the compliant arm and lets go')
"""

from __future__ import annotations

import importlib
import pkgutil

import p2a.sim.scenarios as _package
from p2a.sim.scenarios.base import REGISTRY, Scenario, register
from p2a.sim.takeover.report import TakeoverResult
from p2a.sim.takeover.settings import SettingError
from p2a.sim.takeover.setup import similarity

__all__ = ["Scenario", "register", "get", "scenarios", "store_schemas", "TakeoverResult",
           "similarity", "run_passive", "run_active", "run_spatial", "help_text"]

for _module in pkgutil.iter_modules(_package.__path__):
    if _module.name not in ("base", "registry"):
        importlib.import_module(f"{_package.__name__}.{_module.name}")

from p2a.sim.scenarios.active import run_active  # noqa: E402  (built-ins, imported above)
from p2a.sim.scenarios.passive import run_passive  # noqa: E402
from p2a.sim.scenarios.spatial import run_spatial  # noqa: E402


def scenarios() -> dict[str, Scenario]:
    """Every registered scenario, by name."""
    return dict(REGISTRY)


def get(name: str) -> Scenario:
    """The registered scenario ``name`` (``SettingError`` on ``scenario.name`` if none is)."""
    if name not in REGISTRY:
        raise SettingError("scenario.name", name, f"must be one of {', '.join(REGISTRY)}")
    return REGISTRY[name]


def help_text(indent: int = 2, width: int = 92) -> str:
    """One entry per scenario for ``--help``: its name and its summary, wrapped."""
    import textwrap

    pad = max(len(n) for n in REGISTRY) + 3
    lines = []
    for name, sc in REGISTRY.items():
        body = textwrap.wrap(sc.summary, width - indent - pad) or [""]
        lines.append(" " * indent + name.ljust(pad) + body[0])
        lines += [" " * (indent + pad) + b for b in body[1:]]
    return "\n".join(lines)


def store_schemas() -> None:
    """Register the takeover's schemas in Hydra's config store: each scenario's as
    ``scenario/<name>`` (done by :func:`register`), the world's as ``sim/panda_schema``
    and the goals' as ``goals_schema``. A key a schema lacks, or a value of the wrong type,
    then fails at composition; the ranges are checked when the run is prepared."""
    from hydra.core.config_store import ConfigStore

    from p2a.sim.physics.world_config import WorldConfig
    from p2a.sim.takeover.outcome import Goals

    store = ConfigStore.instance()
    for sc in REGISTRY.values():
        store.store(group="scenario", name=sc.name, node=sc.schema)
    store.store(group="sim", name="panda_schema", node=WorldConfig)
    store.store(name="goals_schema", node=Goals)
