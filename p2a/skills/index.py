"""Similarity-invariant signatures of every skill's prefixes: which few skills a prompt could be.

Classifying a prompt aligns it with every skill (:class:`p2a.skills.library.SkillLibrary`), which grows
linearly with the library. The index narrows that to a few candidates first. A curve's
signature is its ``points`` samples at equal arc length, as complex numbers, centred and
scaled to unit norm: u. For two signatures the best rotation and scale of one onto the other
(Procrustes without reflection) leaves a residual of 1 − |⟨u, v⟩|², so |⟨u, v⟩| ranks
candidates exactly as a similarity-invariant fit of the resampled curves would, at the cost
of one complex dot product. Each skill holds the signatures of its prefixes at ``prefixes``
fractions of its arc length (the prompt covers an unknown part of the demo), for each of its
renditions; a skill's match is its best prefix of any rendition, as the library scores a skill
by its best-fitting rendition.

A library whose alignment has a tempo prior (the default's: a prefix of L samples fits a
k-sample prompt at a cost of 0.3·log²(L/k), one beyond 1.5× of k twice as badly) ranks with
that prior too (:class:`TempoPrior`): each prefix keeps its sample count, and its match
becomes the alignment's score approximated from the signatures, r·√(1 − |⟨u, v⟩|²) (r the
prompt's root-mean-square radius over its path length: the mean distance the fit leaves, in
the library's units) plus the prior. Without it a short prefix of any curve blown up to the
prompt's size competes with the skill's own prefix of the prompt's pace, which the alignment
would never prefer.

    >>> t = np.linspace(0, 1, 200)
    >>> index = SignatureIndex()
    >>> index.add("line", np.c_[t, 0 * t]); index.add("arc", np.c_[np.cos(3 * t), np.sin(3 * t)])
    >>> index.query(2.0 * np.c_[np.cos(3 * t[:80]), np.sin(3 * t[:80])] + 1.0, 1)
    ['arc']
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from p2a.geometry.paths import arc_length, arc_length_resample
from p2a.validation import positive_int


def signature(points: np.ndarray, n: int) -> np.ndarray:
    """(n,) complex: ``points`` (k, 2) at n equal arc-length steps, centred, unit norm (all
    zero for a curve that has not moved)."""
    xy = arc_length_resample(points, n)
    z = xy[:, 0] + 1j * xy[:, 1]
    z = z - z.mean()
    return z / max(np.linalg.norm(z), 1e-300)


@dataclass(frozen=True)
class TempoPrior:
    """The tempo prior of a time-sampled prompt, as ``ProcrustesAlignment`` applies it
    (:class:`~p2a.alignment.procrustes.ProcrustesAlignment`): a prefix of L samples for a
    k-sample prompt costs ``weight`` · log²(L/k); with ``factor`` (the alignment's
    ``tempo_factor``, where it has a ``tempo_range``) one beyond ``range`` (its
    ``pace_range``) of k counts its misfit ``factor`` times plus the cost at ``range``.

    >>> prior = TempoPrior(1.5, 0.3, 2.0)
    >>> [round(float(c), 4) for c in prior.cost(np.array([0.01, 0.01]), np.array([100, 300]), 100)]
    [0.01, 0.0693]
    """

    range: float
    weight: float
    factor: float | None = None

    @classmethod
    def of(cls, alignment) -> TempoPrior | None:
        """``alignment``'s prior (its ``pace_range``, ``pace_weight``, ``tempo_factor`` where
        it has a ``tempo_range``), or None where it has none or a relative one."""
        rng = getattr(alignment, "pace_range", None)
        if rng is None or getattr(alignment, "relative_pace", None) is not None:
            return None
        factor = getattr(alignment, "tempo_factor", None)
        return cls(float(rng), float(getattr(alignment, "pace_weight", 0.0)),
                   None if getattr(alignment, "tempo_range", None) is None else float(factor))

    def cost(self, misfit: np.ndarray, lengths: np.ndarray, k: int) -> np.ndarray:
        """``misfit`` of prefixes of ``lengths`` samples (broadcast) with the prior added."""
        pace = np.abs(np.log(np.asarray(lengths, float) / max(int(k), 1)))
        if self.factor is None:
            return misfit + self.weight * pace ** 2
        edge = np.log(self.range)
        return (np.where(pace > edge, self.factor * misfit, misfit)
                + self.weight * np.minimum(pace, edge) ** 2)


class SignatureIndex:
    """Prefix signatures of named curves; :meth:`query` returns the best-matching names.
    ``points`` samples per signature, ``prefixes`` prefix fractions per curve (evenly from
    1/prefixes to 1), each with its sample count (for a :class:`TempoPrior`). A name may hold
    several curves (a skill's renditions): its match is the best prefix of any of them.

    >>> t = np.linspace(0, 1, 200)
    >>> index = SignatureIndex()
    >>> index.add("hook", [np.c_[t, 0 * t], np.c_[np.cos(3 * t), np.sin(3 * t)]])  # two renditions
    >>> index.add("zig", np.c_[t, np.abs(np.sin(9 * t))])
    >>> index.query(np.c_[np.cos(3 * t[:80]), np.sin(3 * t[:80])], 1), index.rows
    (['hook'], 3)
    """

    def __init__(self, points: int = 16, prefixes: int = 40):
        self.points = positive_int(points, "index points", minimum=3)
        self.prefixes = positive_int(prefixes, "index prefixes")
        self._names: list[str] = []
        self._sigs = np.zeros((0, self.prefixes, self.points), complex)   # one row per curve
        self._owner = np.zeros(0, int)                                    # its name's index
        # each prefix's sample count (None: an index loaded from a state without them, which
        # ranks by fit alone)
        self._ends: np.ndarray | None = np.zeros((0, self.prefixes), int)

    def __len__(self):
        return len(self._names)

    @property
    def names(self) -> list[str]:
        return list(self._names)

    @property
    def rows(self) -> int:
        """How many curves the index holds (a name of K renditions holds K)."""
        return len(self._owner)

    @property
    def paced(self) -> bool:
        """Whether the index knows its prefixes' sample counts (a :class:`TempoPrior` applies)."""
        return self._ends is not None

    def prefix_ends(self, demo: np.ndarray) -> np.ndarray:
        """(prefixes,) the sample count of each of ``demo``'s prefixes."""
        s = arc_length(np.asarray(demo, float))
        fractions = np.arange(1, self.prefixes + 1) / self.prefixes
        return np.maximum(np.searchsorted(s, fractions * s[-1]) + 1, 2)

    def signatures_of(self, demo: np.ndarray) -> np.ndarray:
        """(prefixes, points) complex signatures of ``demo``'s prefixes."""
        demo = np.asarray(demo, float)
        return np.stack([signature(demo[:end], self.points) for end in self.prefix_ends(demo)])

    def add(self, name: str, demo, signatures: np.ndarray | None = None) -> None:
        """Index ``demo`` (T, 2), or a list of curves, under ``name`` (replacing what it held).
        ``signatures``: their :meth:`signatures_of`, (prefixes, points) or (curves, prefixes,
        points), when already computed."""
        several = isinstance(demo, (list, tuple)) and len(demo) and np.ndim(demo[0]) == 2
        curves = list(demo) if several else [demo]
        if signatures is None:
            signatures = np.stack([self.signatures_of(c) for c in curves])
        sig = np.asarray(signatures, complex)
        if sig.ndim == 2:
            sig = sig[None]
        if sig.ndim != 3 or sig.shape[1:] != (self.prefixes, self.points) or not len(sig):
            raise ValueError(f"index signatures must be (curves, {self.prefixes}, {self.points}), "
                             f"got {sig.shape}")
        if len(curves) != len(sig):
            raise ValueError(f"{len(curves)} curves but {len(sig)} signatures")
        ends = np.stack([self.prefix_ends(c) for c in curves])
        if name not in self._names:
            self._names.append(name)
            self._put_rows(len(self._owner), len(self._owner), sig, ends, len(self._names) - 1)
            return
        i = self._names.index(name)        # replaced where it stands: the names keep their order
        rows = np.flatnonzero(self._owner == i)
        self._put_rows(rows[0], rows[-1] + 1, sig, ends, i)

    def _put_rows(self, lo: int, hi: int, sig: np.ndarray, ends: np.ndarray, owner: int) -> None:
        """Rows ``lo`` … ``hi`` − 1 replaced by curves of ``owner`` (signatures, ends)."""
        self._sigs = np.concatenate([self._sigs[:lo], sig, self._sigs[hi:]])
        self._owner = np.concatenate([self._owner[:lo], np.full(len(sig), owner), self._owner[hi:]])
        if self._ends is not None:
            self._ends = np.concatenate([self._ends[:lo], ends, self._ends[hi:]])

    def remove(self, name: str) -> None:
        i = self._names.index(name)
        del self._names[i]
        keep = self._owner != i
        self._sigs = self._sigs[keep]
        self._owner = self._owner[keep] - (self._owner[keep] > i)
        if self._ends is not None:
            self._ends = self._ends[keep]

    def rename(self, old: str, new: str) -> None:
        self._names[self._names.index(old)] = new

    def match(self, prompt: np.ndarray, tempo: TempoPrior | None = None) -> np.ndarray:
        """(len,) each name's best |⟨u, v⟩| over its curves' prefixes (1: a perfect
        similarity fit); with ``tempo`` (and an index that knows its prefixes' sample
        counts, :attr:`paced`), minus the best approximate score of the prompt's alignment
        with the prior (see the module): higher is better either way."""
        prompt = np.asarray(prompt, float)
        fit = np.abs(self._sigs.conj() @ signature(prompt, self.points))
        if tempo is None or self._ends is None:
            best = fit.max(axis=1)
        else:
            xy = arc_length_resample(prompt, self.points)
            r = (np.sqrt(np.mean(np.sum((xy - xy.mean(axis=0)) ** 2, axis=1)))
                 / max(float(arc_length(prompt)[-1]), 1e-300))
            misfit = r * np.sqrt(np.maximum(1.0 - fit ** 2, 0.0))
            best = -tempo.cost(misfit, self._ends, len(prompt)).min(axis=1)
        if len(best) == len(self._names):   # one curve a name (rows in name order)
            return best
        out = np.full(len(self._names), -np.inf)
        np.maximum.at(out, self._owner, best)
        return out

    def query(self, prompt: np.ndarray, k: int, tempo: TempoPrior | None = None) -> list[str]:
        """The ``k`` names whose prefixes fit ``prompt`` best (with ``tempo``: score best
        under that prior, :meth:`match`), best first."""
        m = self.match(prompt, tempo)
        k = min(int(k), len(m))
        top = np.argpartition(-m, k - 1)[:k]
        return [self._names[i] for i in top[np.argsort(-m[top])]]

    def state(self) -> dict:
        """The index as plain data: ``owners`` (rows,) names each row's name; it is left out
        when every name holds one curve (the format of an index of one curve a name).
        ``ends`` (rows, prefixes): each prefix's sample count (a state without it loads as an
        index that ranks by fit alone)."""
        st = {"points": self.points, "prefixes": self.prefixes, "names": list(self._names),
              "signatures": np.stack([self._sigs.real, self._sigs.imag], axis=-1)}
        if self.rows != len(self._names):
            st["owners"] = self._owner.tolist()
        if self._ends is not None:
            st["ends"] = self._ends.tolist()
        return st

    @classmethod
    def from_state(cls, state: dict) -> SignatureIndex:
        index = cls(state["points"], state["prefixes"])
        sig = np.asarray(state["signatures"], float)
        sig = sig[..., 0] + 1j * sig[..., 1]
        owners = np.asarray(state.get("owners", range(len(state["names"]))), int)
        if (sig.shape != (len(owners), index.prefixes, index.points)
                or set(owners.tolist()) != set(range(len(state["names"])))
                or np.any(np.diff(owners) < 0)):
            raise ValueError("index signatures do not match its names and sizes")
        ends = None if state.get("ends") is None else np.asarray(state["ends"], int).reshape(
            -1, index.prefixes)
        if ends is not None and len(ends) != len(owners):
            raise ValueError("index prefix ends do not match its signatures")
        index._names, index._sigs, index._owner, index._ends = list(state["names"]), sig, owners, ends
        return index


__all__ = ["SignatureIndex", "TempoPrior", "signature"]
