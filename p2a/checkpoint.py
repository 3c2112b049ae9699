"""One-file, versioned checkpoints that ``torch.load(path, weights_only=True)`` can read.

The file is a dict ``{"format": "p2a", "kind": ..., "version": ..., "state": ...}`` holding only
plain containers, numbers, strings and tensors. It is written to a temporary file in the same
folder and renamed over the target, so a crash never leaves a half-written checkpoint.
"""

from __future__ import annotations

import pickle
import zipfile
from pathlib import Path

import numpy as np
import torch

from p2a.atomic import atomic_open

FORMAT = "p2a"
VERSION = 1


def to_tensor(a) -> torch.Tensor:
    """``a`` as a float64 tensor of its own (a copy: a drawing's strokes are read-only arrays,
    which torch would share and warn about)."""
    return torch.from_numpy(np.array(a, dtype=np.float64))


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
    """Read a checkpoint of ``kind`` and return its state; ``ValueError`` on anything else.

    A file that is not a p2a checkpoint is refused with a message naming it and saying what
    it is instead: ``<path> is not a p2a checkpoint: it is a text file, not a torch file (it
    begins 'hello')``; likewise for an empty file, a truncated or corrupt torch file, a zip
    archive, a NumPy file, and a torch file of another kind (another dict, a tensor, a
    pickled model).
    """
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"checkpoint {path} is a directory, not a checkpoint file")
    if not path.exists():
        raise ValueError(f"checkpoint {path} does not exist")
    if not path.is_file():
        raise ValueError(f"checkpoint {path} is not a regular file")
    if path.stat().st_size == 0:
        raise ValueError(f"{path} is not a p2a checkpoint: the file is empty")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises many kinds on a file it cannot read
        raise ValueError(f"{path} is not a p2a checkpoint: {_unreadable(path, exc)}") from None
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise ValueError(f"{path} is not a p2a checkpoint: {_foreign(payload)}")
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


def _unreadable(path: Path, exc: Exception) -> str:
    """What a file that torch cannot read is, in words (for the error message)."""
    try:
        with open(path, "rb") as f:
            head = f.read(4096)
    except OSError as err:
        return f"it cannot be read ({err.strerror or err})"
    if zipfile.is_zipfile(path):  # torch's own format is a zip archive holding data.pkl
        try:
            with zipfile.ZipFile(path) as z:
                names = z.namelist()
        except (OSError, zipfile.BadZipFile):
            names = []
        if not any(n == "data.pkl" or n.endswith("/data.pkl") for n in names):
            return "it is a zip archive, not a torch file"
        if isinstance(exc, pickle.UnpicklingError):
            return ("it is a torch file of another kind: it holds objects other than tensors "
                    "and plain containers (a pickled model, say), which a p2a checkpoint never does")
        return "it is a corrupt torch file"
    if head.startswith(b"PK"):
        return "it is a truncated or corrupt torch file (a zip archive cut short)"
    if head.startswith(b"\x93NUMPY"):
        return "it is a NumPy .npy file, not a torch file"
    if head[:1] == b"\x80":  # a pickle, as torch's old format and plain pickle files are
        if isinstance(exc, EOFError):
            return "it is a truncated or corrupt torch or pickle file"
        return ("it is a corrupt pickle, or a torch file of another kind holding objects other "
                "than tensors and plain containers")
    if b"\x00" not in head:
        try:
            text = head.decode("utf-8")
        except UnicodeDecodeError as err:  # a character cut short by the 4 KiB head is text
            text = head[:err.start].decode("utf-8") if err.reason == "unexpected end of data" else None
        if text is not None:
            first = next((line.strip() for line in text.splitlines() if line.strip()), "")
            begins = f" (it begins {first[:40]!r})" if first else ""
            return f"it is a text file, not a torch file{begins}"
    return "it is not a torch file"


def _foreign(payload) -> str:
    """What a torch file that is not a p2a checkpoint holds, in words."""
    if isinstance(payload, dict):
        keys = ", ".join(repr(k) for k in list(payload)[:5]) + (", ..." if len(payload) > 5 else "")
        return (f"it is a torch file of another kind, a dict with keys {keys or '(none)'} "
                f"(a p2a checkpoint has 'format': {FORMAT!r})")
    return f"it is a torch file of another kind, holding a {type(payload).__name__}"
