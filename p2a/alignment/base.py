"""The alignment protocol: :class:`AlignmentStrategy`, what it finds (:class:`Alignment`), and
the registry that configs name strategies by.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field

import numpy as np

from p2a.geometry.similarity import Similarity


@dataclass
class Alignment:
    """What an alignment strategy found.

    ``transform`` maps the demonstration's frame onto the prompt's; ``residual`` is a
    scale-free misfit (0 for an exact moved prefix); the prompt corresponds to the
    ``matched_length`` demo samples from ``matched_start`` (0: a prefix) up to
    :attr:`matched_end`; ``score`` is what a skill library ranks skills by (lower is better:
    the residual plus any prior the strategy adds; the residual if it adds none); ``info``
    holds strategy details for plots.
    """

    transform: Similarity
    residual: float  # mean distance of corresponding points / the prompt's path length
    matched_length: int
    info: dict = field(default_factory=dict)
    matched_start: int = 0
    score: float | None = None

    def __post_init__(self):
        self.score = float(self.residual if self.score is None else self.score)

    @property
    def matched_end(self) -> int:
        """Index after the last matched demo sample: where the continuation starts."""
        return self.matched_start + self.matched_length
#: registered name -> strategy class (every subclass of AlignmentStrategy that names itself)
ALIGNMENTS: dict[str, type[AlignmentStrategy]] = {}


class AlignmentStrategy:
    """The alignment protocol: a strategy has a ``name`` and maps a demonstration (T, d) and a
    prompt (k, d) to an :class:`Alignment`. A new strategy is one subclass with :meth:`align`
    (and, to batch a library's classification, :meth:`align_many`): a subclass that sets
    ``name`` in its own body is registered under it when the class is defined, so configs can
    name it (``alignment: {name: identity, ...}``; the other keys are its constructor's
    keywords). A later class of the same name replaces the earlier one.

    >>> from p2a.geometry import Similarity, path_length
    >>> class Identity(AlignmentStrategy):
    ...     name = "identity"
    ...     def align(self, demo, prompt):
    ...         n = min(len(demo), len(prompt))
    ...         misfit = np.linalg.norm(demo[:n] - prompt[:n], axis=1).mean() / path_length(prompt)
    ...         return Alignment(Similarity.identity(demo.shape[1]), float(misfit), n)
    >>> make_alignment("identity").align_many([np.eye(2)], np.eye(2))[0].score
    0.0
    """

    name = "abstract"

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        name = cls.__dict__.get("name")      # its own name, not one inherited
        if name is not None:
            if not isinstance(name, str) or not name.strip():
                raise ValueError(f"alignment {cls.__qualname__}: name must be a non-empty "
                                 f"string, got {name!r}")
            ALIGNMENTS[name] = cls

    def align(self, demo: np.ndarray, prompt: np.ndarray) -> Alignment:
        raise NotImplementedError

    def align_many(self, demos: list[np.ndarray], prompt: np.ndarray) -> list[Alignment]:
        """``prompt`` aligned with each of ``demos`` (one by one unless overridden)."""
        return [self.align(d, prompt) for d in demos]
def register_alignment(cls: type[AlignmentStrategy], name: str | None = None) -> None:
    """Make ``cls`` buildable by ``name`` (default: its ``name``) in :func:`make_alignment`.
    Subclasses that set ``name`` are registered already; this is for another name, or for
    callers written before that."""
    if not (isinstance(cls, type) and issubclass(cls, AlignmentStrategy)):
        raise ValueError(f"an alignment must subclass AlignmentStrategy, got {cls!r}")
    ALIGNMENTS[cls.name if name is None else name] = cls
def _strategy_class(name) -> type[AlignmentStrategy]:
    """The class registered as ``name``; a dotted ``"package.module.Class"`` not registered yet
    is imported first (how a config names a strategy from a module nothing else imports)."""
    if isinstance(name, str) and name not in ALIGNMENTS and "." in name:
        module, _, attr = name.rpartition(".")
        try:
            cls = getattr(importlib.import_module(module), attr)
        except (ImportError, AttributeError) as exc:
            raise ValueError(f"unknown alignment {name!r}: cannot import it ({exc})") from None
        if not (isinstance(cls, type) and issubclass(cls, AlignmentStrategy)):
            raise ValueError(f"alignment {name!r} is not an AlignmentStrategy subclass")
        return cls
    if not isinstance(name, str) or name not in ALIGNMENTS:
        raise ValueError(f"unknown alignment {name!r}; known: {sorted(ALIGNMENTS)}")
    return ALIGNMENTS[name]
def make_alignment(spec) -> AlignmentStrategy:
    """Build an alignment strategy from a registered name (``"paper"``, ``"procrustes"``, …),
    ``{"name": ..., **params}``, or pass an :class:`AlignmentStrategy` through."""
    if isinstance(spec, AlignmentStrategy):
        return spec
    if isinstance(spec, str):
        spec = {"name": spec}
    if not isinstance(spec, dict) or "name" not in spec:
        raise ValueError(f"alignment must be a registered name ({sorted(ALIGNMENTS)}) or a dict "
                         f"with 'name', got {spec!r}")
    params = {k: v for k, v in spec.items() if k != "name"}
    try:
        return _strategy_class(spec["name"])(**params)
    except TypeError as exc:
        raise ValueError(f"bad parameters for alignment {spec['name']!r}: {exc}") from None


__all__ = ["Alignment", "AlignmentStrategy", "register_alignment", "make_alignment"]
