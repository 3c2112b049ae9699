"""Config nodes at the library boundary: Hydra / OmegaConf nodes and plain dicts look the same."""

from __future__ import annotations

from omegaconf import DictConfig, ListConfig, OmegaConf


def plain(node):
    """An OmegaConf node as plain, resolved containers; anything else unchanged.

    >>> plain(OmegaConf.create({"a": "${b}", "b": 1}))
    {'a': 1, 'b': 1}
    """
    if isinstance(node, (DictConfig, ListConfig)):
        return OmegaConf.to_container(node, resolve=True)
    return node
