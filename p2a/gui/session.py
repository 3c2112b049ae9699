"""Session files of the drawing GUI: demos, the prompt and the SkillLibrary checkpoint.

One file written with ``torch.save`` that loads with ``torch.load(..., weights_only=True)``:
tensors, strings, numbers and dicts only, no pickled objects. Writes are atomic (temporary file
in the same folder, then ``os.replace``).

>>> import tempfile, os, numpy as np
>>> f = os.path.join(tempfile.mkdtemp(), "s.pt")
>>> save_session(f, Session(demos={"a": np.zeros((3, 2))}, current="a"))
>>> load_session(f).demos["a"].shape
(3, 2)

A drawing of several strokes (a demo, the prompt) is stored as its samples one stroke after
another, with the strokes' lengths and pen-up gaps beside them (``strokes``), so that an
older reader still finds a ``(T, 2)`` array:

>>> from p2a.drawing import Drawing
>>> ka = Drawing([np.zeros((3, 2)), np.ones((2, 2))], gaps=[0.5])
>>> save_session(f, Session(demos={"ka": ka}))
>>> load_session(f).demos["ka"] == ka
True
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from p2a.atomic import atomic_open

FORMAT = "p2a.gui.session"
VERSION = 1


@dataclass
class Session:
    """What a session file holds.

    ``demos``: skill name -> ``(T, 2)`` demo or a :class:`~p2a.drawing.Drawing` of several
    strokes (trained skills and the one being drawn); ``library``: the SkillLibrary (or
    None); ``prompt``: ``(k, 2)``, a Drawing, or None; ``current``: the
    name of the skill being taught; ``meta``: small settings (pen speed, dt, board size).
    """

    demos: dict[str, np.ndarray] = field(default_factory=dict)
    library: object | None = None
    prompt: np.ndarray | None = None
    current: str | None = None
    meta: dict = field(default_factory=dict)


def library_payload(library) -> dict:
    """The SkillLibrary's checkpoint state (configs, demos, GP state) as a plain dict."""
    return library.state()


def library_from_payload(payload: dict):
    """Rebuild a SkillLibrary from :func:`library_payload`'s dict (``ValueError`` if invalid)."""
    from p2a.skills.library import SkillLibrary

    return SkillLibrary.from_state(payload)


def _tensor(a) -> torch.Tensor:
    strokes = getattr(a, "strokes", None)
    a = np.concatenate(strokes) if strokes is not None else a
    return torch.as_tensor(np.asarray(a, dtype=np.float64))


def _layout(a) -> dict | None:
    """A Drawing's stroke lengths and gaps (NaN: unknown) as tensors, and its ``lifted``;
    None for an array."""
    strokes = getattr(a, "strokes", None)
    if strokes is None:
        return None
    gaps = [np.nan if g is None else g for g in a.gaps]
    return {"lengths": torch.as_tensor([len(s) for s in strokes], dtype=torch.int64),
            "gaps": torch.as_tensor(gaps, dtype=torch.float64), "lifted": bool(a.lifted)}


def _strokes(points: np.ndarray, layout, what: str):
    """``points`` cut into the Drawing ``layout`` describes (None: the array as it is)."""
    if layout is None:
        return points
    from p2a.drawing import Drawing

    try:
        lengths = [int(n) for n in layout["lengths"].tolist()]
        gaps = [None if np.isnan(g) else float(g) for g in layout["gaps"].tolist()]
        lifted = layout.get("lifted", False) is True
    except (KeyError, TypeError, AttributeError, ValueError):
        raise ValueError(f"session: bad stroke layout of {what}") from None
    if sum(lengths) != len(points) or min(lengths, default=0) < 1:
        raise ValueError(f"session: the strokes of {what} do not add up to its {len(points)} samples")
    cuts = np.cumsum(lengths)[:-1]
    return Drawing(np.split(points, cuts), gaps, lifted)


def save_session(path, session: Session) -> None:
    """Write ``session`` to ``path`` atomically (any old file stays if writing fails)."""
    path = Path(path)
    payload = {
        "format": FORMAT,
        "version": VERSION,
        "demos": {str(k): _tensor(v) for k, v in session.demos.items()},
        "library": None if session.library is None else library_payload(session.library),
        "prompt": None if session.prompt is None else _tensor(session.prompt),
        "current": session.current,
        "meta": dict(session.meta),
        "strokes": {str(k): _layout(v) for k, v in session.demos.items() if _layout(v) is not None},
        "prompt_strokes": None if session.prompt is None else _layout(session.prompt),
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_open(path) as fh:
        torch.save(payload, fh)


def _array(v, what: str) -> np.ndarray:
    if not isinstance(v, torch.Tensor):
        raise ValueError(f"session: {what} is not a tensor")
    a = v.detach().cpu().numpy().astype(np.float64)
    if a.ndim != 2 or a.shape[1] != 2 or not np.all(np.isfinite(a)):
        raise ValueError(f"session: {what} must be a finite (T, 2) array, got shape {a.shape}")
    return a


def load_session(path) -> Session:
    """Read a session file; any problem raises ``ValueError`` naming it."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"session file {path} does not exist")
    try:
        payload = torch.load(path, weights_only=True, map_location="cpu")
    except Exception as exc:  # torch.load raises many kinds on a damaged file
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        if "weights only" in first.lower() or "weights_only" in first.lower():
            first = "it holds pickled Python objects, which are refused"
        raise ValueError(f"{path} is not a readable session file ({first})") from None
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise ValueError(f"{path} is not a p2a GUI session file")
    if payload.get("version") != VERSION:
        raise ValueError(f"{path}: unsupported session version {payload.get('version')!r}")
    demos_in = payload.get("demos")
    if not isinstance(demos_in, dict):
        raise ValueError(f"{path}: session has no demos table")
    layouts = payload.get("strokes") if isinstance(payload.get("strokes"), dict) else {}
    demos = {str(k): _strokes(_array(v, f"demo {k!r}"), layouts.get(k), f"demo {k!r}")
             for k, v in demos_in.items()}
    prompt = payload.get("prompt")
    prompt = None if prompt is None else _strokes(_array(prompt, "prompt"),
                                                  payload.get("prompt_strokes"), "the prompt")
    library = None
    if payload.get("library") is not None:
        try:
            library = library_from_payload(payload["library"])
        except ValueError as exc:
            raise ValueError(f"{path}: bad skill library: {exc}") from None
    current = payload.get("current")
    meta = payload.get("meta") if isinstance(payload.get("meta"), dict) else {}
    return Session(demos, library, prompt, current if isinstance(current, str) else None, meta)
