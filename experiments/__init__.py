"""The research apps (Hydra, configs in conf/). Importing the package registers the schemas that
conf/ files shared by several apps list first in their defaults (:func:`store_schemas`)."""

from __future__ import annotations

from dataclasses import dataclass

from hydra.core.config_store import ConfigStore

from p2a.predictors.base import REPLAY_SETTINGS


@dataclass
class ReplayModel:
    """The replay peer's model node: :class:`~p2a.predictors.replay.ProcrustesReplay` with
    :data:`~p2a.predictors.base.REPLAY_SETTINGS` (GeoGP's default tempo prior and coarse pass,
    so the two share their alignment and differ only in what follows it)."""

    _target_: str = "p2a.ProcrustesReplay"
    pace_range: float | None = REPLAY_SETTINGS["pace_range"]
    pace_weight: float = REPLAY_SETTINGS["pace_weight"]
    tempo_range: float | None = REPLAY_SETTINGS["tempo_range"]
    tempo_factor: float = REPLAY_SETTINGS["tempo_factor"]
    relative_pace: float | None = REPLAY_SETTINGS["relative_pace"]
    coarse_points: int | None = REPLAY_SETTINGS["coarse_points"]


def store_schemas() -> None:
    """Register the shared schemas: ``replay_model`` (the model node of
    conf/model/procrustes_replay.yaml)."""
    ConfigStore.instance().store(name="replay_model", node=ReplayModel)


store_schemas()
