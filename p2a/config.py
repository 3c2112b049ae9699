"""Config nodes at the library boundary: Hydra / OmegaConf nodes and plain dicts look the same;
an app's settings checked once, by its schema."""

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


def checked(cfg):
    """The settings object of a composed structured config: its dataclasses built, so that
    their ``__post_init__`` range checks run. A failed check ends the app with the one line
    ``error: <what is wrong>``.

    >>> from dataclasses import dataclass
    >>> @dataclass
    ... class App:
    ...     n: int = 1
    ...     def __post_init__(self):
    ...         if self.n < 1:
    ...             raise ValueError(f"n must be >= 1, got {self.n}")
    >>> checked(OmegaConf.merge(OmegaConf.structured(App), {"n": 0}))
    Traceback (most recent call last):
    SystemExit: error: n must be >= 1, got 0
    """
    try:
        return OmegaConf.to_object(cfg)
    except ValueError as e:
        raise SystemExit(f"error: {e}") from None
