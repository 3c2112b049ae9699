"""One source of truth: every setting's default is written once, in its schema (a dataclass
in the ConfigStore, or a ``_target_``'s signature); a conf/ YAML file only selects and
overrides, and fails here when it restates a default."""

import importlib
import inspect
import pkgutil
from dataclasses import asdict
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.config_store import ConfigStore
from hydra.core.plugins import Plugins
from hydra.errors import ConfigCompositionException, HydraException
from hydra.utils import get_object
from omegaconf import OmegaConf

import experiments
from p2a import GeoGP
from p2a.model.presets import PRESETS, config_from
from p2a.sim.physics.world import WorldConfig
from p2a.sim.takeover.outcome import Goals

CONF = Path(__file__).resolve().parents[1] / "conf"


def _scenarios() -> dict:
    """The registered takeover scenarios (imported here, so that collecting this file does not
    build the takeover's modules)."""
    from p2a.sim.scenarios.registry import scenarios, store_schemas

    store_schemas()
    return scenarios()


SCENARIO_NAMES = ["active", "passive", "spatial"]


def _yaml(*parts) -> dict:
    """The values a YAML file writes out (its defaults list, naming its schema, left out)."""
    values = OmegaConf.to_container(OmegaConf.load(CONF.joinpath(*parts)), resolve=True)
    values.pop("defaults", None)
    return values


def _compose(*overrides):
    _scenarios()
    import experiments.takeover  # noqa: F401  (registers takeover_schema)
    with initialize_config_dir(config_dir=str(CONF), version_base=None):
        return compose("takeover", overrides=list(overrides))


def test_the_built_in_scenarios_are_registered():
    built_in = sorted(n for n, sc in _scenarios().items()
                      if type(sc).__module__.startswith("p2a."))   # tests may add toys
    assert built_in == SCENARIO_NAMES
    assert not (CONF / "scenario").exists(), "a scenario's settings are its schema, not a YAML"


@pytest.mark.parametrize("name", SCENARIO_NAMES)
def test_the_takeover_app_composes_typed_settings_from_the_schemas(name):
    """conf/ is typed by the settings dataclasses: the composed config is their defaults, a
    value of the wrong type or a key a schema lacks fails at composition."""
    schema = _scenarios()[name].schema
    cfg = _compose(f"scenario={name}")
    assert OmegaConf.get_type(cfg.scenario) is schema
    assert OmegaConf.get_type(cfg.sim) is WorldConfig and OmegaConf.get_type(cfg.goals) is Goals
    assert OmegaConf.to_container(cfg.scenario) == asdict(schema())
    assert OmegaConf.to_container(cfg.sim) == asdict(WorldConfig())
    assert OmegaConf.to_container(cfg.goals) == Goals().as_dict()
    with pytest.raises(ConfigCompositionException):
        _compose(f"scenario={name}", "scenario.channel.loss=abc" if name != "active"
                 else "scenario.hand.stiffness=stiff")
    with pytest.raises(ConfigCompositionException):
        _compose(f"scenario={name}", "scenario.wobble=1")
    with pytest.raises(ConfigCompositionException):
        _compose(f"scenario={name}", "goals.ink_error_mm=big")


def test_geogp_model_entries_build_the_presets():
    assert config_from(_yaml("model", "geogp.yaml")) == GeoGP().config
    assert config_from(_yaml("model", "geogp_paper.yaml")) == config_from("paper")
    assert GeoGP().config == config_from(PRESETS["default"])


# ------------------------------------------------------- no YAML restates a schema default
_NONE = object()


def _register_schemas() -> None:
    """Every app's schemas (registered when its module is imported) and the Hydra plugins'."""
    Plugins.instance()
    for module in pkgutil.iter_modules(experiments.__path__):
        importlib.import_module(f"experiments.{module.name}")


def _stored(path: str):
    """The ConfigStore node at ``path`` (``group/name``) as plain containers, or None."""
    try:
        return OmegaConf.to_container(ConfigStore.instance().load(f"{path}.yaml").node)
    except HydraException:
        return None


def _schema_of(raw: dict, group: str) -> dict:
    """The defaults a YAML file of ``group`` builds on: the ConfigStore schemas its defaults
    list names, each at its package; a primary config's ``hydra`` node typed by Hydra's."""
    tree: dict = {} if group else {"hydra": _stored("hydra/config") or {}}
    for entry in raw.get("defaults", []):
        if not isinstance(entry, str) or entry == "_self_":
            continue                      # a group selection: that file is checked itself
        name, _, package = entry.partition("@")
        path = name[1:] if name.startswith("/") else f"{group}/{name}".strip("/")
        node = _stored(path)
        if node is None:
            continue
        at = tree
        for key in [k for k in package.split(".") if k and k != "_here_"]:
            if not isinstance(at.get(key), dict):
                at[key] = {}
            at = at[key]
        at.update(node)
    return tree


def _signature_defaults(target: str) -> dict:
    try:
        params = inspect.signature(get_object(target)).parameters.values()
    except (ImportError, AttributeError, TypeError, ValueError):
        return {}
    return {p.name: p.default for p in params if p.default is not inspect.Parameter.empty}


def _same(value, default) -> bool:
    if default is _NONE or default == "???" or isinstance(value, bool) != isinstance(default, bool):
        return False
    return value == default


def _restated(value: dict, schema: dict, where: str = "") -> list[str]:
    """The keys of ``value`` (a YAML mapping) whose value equals the default it overrides; a
    ``_target_`` node's defaults are its target's signature, under any schema's."""
    target = value.get("_target_", schema.get("_target_"))
    if isinstance(target, str):
        schema = {**_signature_defaults(target), **schema}
    found = []
    for key, v in value.items():
        if not where and key == "defaults":
            continue
        name = f"{where}.{key}" if where else str(key)
        default = schema.get(key, _NONE)
        if isinstance(v, dict):
            found += _restated(v, default if isinstance(default, dict) else {}, name)
        elif _same(v, default):
            found.append(name)
    return found


def restated_defaults(path: Path, root: Path = CONF) -> list[str]:
    """The keys the YAML file at ``path`` (in the config tree ``root``) sets to their default."""
    raw = OmegaConf.to_container(OmegaConf.load(path))
    group = path.parent.relative_to(root).as_posix().strip(".")
    return _restated(raw, _schema_of(raw, group))


@pytest.mark.parametrize("path", sorted(CONF.rglob("*.yaml")),
                         ids=lambda p: p.relative_to(CONF).as_posix())
def test_no_yaml_restates_a_schema_default(path):
    _register_schemas()
    restated = restated_defaults(path)
    assert not restated, (f"conf/{path.relative_to(CONF).as_posix()} restates the schema "
                          f"default of: {', '.join(restated)}")


def test_the_restated_default_check_catches_a_planted_default(tmp_path):
    """A planted file of each kind — an app's, a group's on a schema, a ``_target_`` node, a
    Hydra launcher's — is caught on exactly the keys that restate a default."""
    _register_schemas()
    planted = {
        "benchmark.yaml": ("defaults: [benchmark_schema, _self_]\n"
                           "benchmark: {seed: 0, min_prompt: 13, shard: {count: 1}}\n"
                           "data: {resample: time}\nhydra: {job: {chdir: false}}\n",
                           ["benchmark.seed", "benchmark.shard.count", "data.resample"]),
        "model/planted.yaml": ("defaults: [/replay_model@model, _self_]\n"
                               "_target_: p2a.bench.method.Method\nhorizon: model\n"
                               "name: x\nmodel: {pace_weight: 0.3, points: 64, stride: 2}\n",
                               ["horizon", "model.pace_weight", "model.points"]),
        "few.yaml": ("peers: {dmp: {_target_: p2a.predictors.dmp.DMPPeer, dt: 0.05, "
                     "phase: arclength}}\n", ["peers.dmp.dt"]),
        "hydra/launcher/planted.yaml": ("defaults: [joblib]\nn_jobs: -1\nverbose: 1\n",
                                        ["n_jobs"]),
    }
    for name, (text, expected) in planted.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        assert restated_defaults(path, tmp_path) == expected, name
