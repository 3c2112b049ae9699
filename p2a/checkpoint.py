"""One-file, versioned checkpoints that ``torch.load(path, weights_only=True)`` can read.

The file is a dict ``{"format": "p2a", "kind": ..., "version": ..., "state": ...}`` holding only
plain containers, numbers, strings and tensors. It is written to a temporary file in the same
folder and renamed over the target, so a crash never leaves a half-written checkpoint.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from p2a.atomic import atomic_open

FORMAT = "p2a"
VERSION = 1


def to_tensor(a) -> torch.Tensor:
    return torch.as_tensor(np.asarray(a, dtype=np.float64))


def to_numpy(t) -> np.ndarray:
    if isinstance(t, torch.Tensor):
        return t.detach().cpu().numpy().astype(np.float64)
    return np.asarray(t, dtype=np.float64)


def plain_config(cfg):
    """Check that a config holds only what ``weights_only`` loading accepts."""
    if isinstance(cfg, dict):
        return {str(k): plain_config(v) for k, v in cfg.items()}
    if isinstance(cfg, (list, tuple)):
        return [plain_config(v) for v in cfg]
    if cfg is None or isinstance(cfg, (bool, int, float, str)):
        return cfg
    raise ValueError(f"cannot save a config holding a {type(cfg).__name__}: give it as a "
                     "config node (name or _target_ dict) instead of an object")


def save(path, kind: str, state: dict) -> None:
    """Atomically write ``state`` as a checkpoint of ``kind``."""
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"checkpoint path {path} is a directory")
    if not path.parent.exists():
        raise ValueError(f"folder {path.parent} does not exist")
    payload = {"format": FORMAT, "kind": kind, "version": VERSION, "state": state}
    with atomic_open(path) as f:
        torch.save(payload, f)


def load(path, kind: str) -> dict:
    """Read a checkpoint of ``kind`` and return its state; ``ValueError`` on anything else."""
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"checkpoint {path} is a directory, not a checkpoint file")
    if not path.exists():
        raise ValueError(f"checkpoint {path} does not exist")
    if not path.is_file():
        raise ValueError(f"checkpoint {path} is not a regular file")
    if path.stat().st_size == 0:
        raise ValueError(f"checkpoint {path} is empty")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:
        raise ValueError(f"checkpoint {path} is corrupt or not a torch file: "
                         f"{type(exc).__name__}") from None
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise ValueError(f"{path} is not a p2a checkpoint")
    version = payload.get("version")
    if not isinstance(version, int) or version > VERSION:
        raise ValueError(f"checkpoint {path} has version {version!r}; this p2a reads up to "
                         f"version {VERSION} (upgrade p2a)")
    if payload.get("kind") != kind:
        raise ValueError(f"checkpoint {path} holds a {payload.get('kind')!r}, not a {kind}")
    state = payload.get("state")
    if not isinstance(state, dict):
        raise ValueError(f"checkpoint {path} has no state")
    return state
