"""One source of truth: every default a conf/ YAML file writes out equals the Python default
it mirrors, so a default changed in one place and not the other fails here."""

import inspect
from dataclasses import asdict
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.errors import ConfigCompositionException
from omegaconf import OmegaConf

from p2a import CartesianGP, GeoGP, ProcrustesReplay
from p2a.model.presets import PRESETS, config_from
from p2a.predictors.dmp import DMPPeer
from p2a.sim.physics.world import WorldConfig
from p2a.sim.takeover.outcome import Goals
from p2a.sim.takeover.settings import SCENARIO_TYPES, SCENARIOS, store_schemas

CONF = Path(__file__).resolve().parents[1] / "conf"


def _yaml(*parts, node: str | None = None) -> dict:
    """The values a YAML file writes out (its defaults list, naming its schema, left out)."""
    cfg = OmegaConf.load(CONF.joinpath(*parts))
    values = OmegaConf.to_container(cfg if node is None else cfg[node], resolve=True)
    values.pop("defaults", None)
    return values


def _compose(*overrides):
    store_schemas()
    with initialize_config_dir(config_dir=str(CONF), version_base=None):
        return compose("takeover", overrides=list(overrides))


def _defaults(cls) -> dict:
    return {k: p.default for k, p in inspect.signature(cls.__init__).parameters.items()
            if p.default is not inspect.Parameter.empty}


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_scenario_yaml_is_the_python_defaults(name):
    assert _yaml("scenario", f"{name}.yaml") == SCENARIOS[name]


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_the_takeover_app_composes_typed_settings_from_the_schemas(name):
    """conf/ is typed by the settings dataclasses: the composed config is their defaults, a
    value of the wrong type or a key a schema lacks fails at composition."""
    cfg = _compose(f"scenario={name}")
    assert OmegaConf.get_type(cfg.scenario) is SCENARIO_TYPES[name]
    assert OmegaConf.get_type(cfg.sim) is WorldConfig and OmegaConf.get_type(cfg.goals) is Goals
    assert OmegaConf.to_container(cfg.scenario) == SCENARIOS[name]
    assert OmegaConf.to_container(cfg.sim) == asdict(WorldConfig())
    assert OmegaConf.to_container(cfg.goals) == Goals().as_dict()
    with pytest.raises(ConfigCompositionException):
        _compose(f"scenario={name}", "scenario.channel.loss=abc" if name != "active"
                 else "scenario.hand.stiffness=stiff")
    with pytest.raises(ConfigCompositionException):
        _compose(f"scenario={name}", "scenario.wobble=1")
    with pytest.raises(ConfigCompositionException):
        _compose(f"scenario={name}", "goals.ink_error_mm=big")


def test_sim_yaml_is_world_config():
    assert _yaml("sim", "panda.yaml") == asdict(WorldConfig())


def test_takeover_goals_are_the_goal_defaults():
    assert _yaml("takeover.yaml", node="goals") == Goals().as_dict()


def test_geogp_model_entries_build_the_presets():
    assert config_from(_yaml("model", "geogp.yaml")) == GeoGP().config
    assert config_from(_yaml("model", "geogp_paper.yaml")) == config_from("paper")
    assert GeoGP().config == config_from(PRESETS["default"])


@pytest.mark.parametrize("entry, cls", [("cartesian_gp.yaml", CartesianGP),
                                        ("procrustes_replay.yaml", ProcrustesReplay),
                                        ("dmp.yaml", DMPPeer)])
def test_peer_model_entries_write_their_python_defaults(entry, cls):
    """A peer's entry may only spell out a value equal to the class default, except where
    the entry says why it differs (the replay shares GeoGP's tempo prior)."""
    node = {k: v for k, v in _yaml("model", entry)["model"].items() if k != "_target_"}
    defaults = _defaults(cls)
    shared = ("pace_range", "pace_weight", "tempo_range", "tempo_factor", "coarse_points")
    shared_with_geogp = {k: PRESETS["default"]["alignment"][k] for k in shared}
    for key, value in node.items():
        expected = shared_with_geogp[key] if cls is ProcrustesReplay and key in shared_with_geogp \
            else defaults[key]
        assert value == expected, f"conf/model/{entry}: {key}={value!r}, Python {expected!r}"
