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

    >>> t = np.linspace(0, 1, 200)
    >>> index = SignatureIndex()
    >>> index.add("line", np.c_[t, 0 * t]); index.add("arc", np.c_[np.cos(3 * t), np.sin(3 * t)])
    >>> index.query(2.0 * np.c_[np.cos(3 * t[:80]), np.sin(3 * t[:80])] + 1.0, 1)
    ['arc']
"""

from __future__ import annotations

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


class SignatureIndex:
    """Prefix signatures of named curves; :meth:`query` returns the best-matching names.
    ``points`` samples per signature, ``prefixes`` prefix fractions per curve (evenly from
    1/prefixes to 1). A name may hold several curves (a skill's renditions): its match is the
    best prefix of any of them.

    >>> t = np.linspace(0, 1, 200)
    >>> index = SignatureIndex()
    >>> index.add("hook", [np.c_[t, 0 * t], np.c_[np.cos(3 * t), np.sin(3 * t)]])  # two renditions
    >>> index.add("zig", np.c_[t, np.abs(np.sin(9 * t))])
    >>> index.query(np.c_[np.cos(3 * t[:80]), np.sin(3 * t[:80])], 1), index.rows
    (['hook'], 3)
    """

    def __init__(self, points: int = 16, prefixes: int = 20):
        self.points = positive_int(points, "index points", minimum=3)
        self.prefixes = positive_int(prefixes, "index prefixes")
        self._names: list[str] = []
        self._sigs = np.zeros((0, self.prefixes, self.points), complex)   # one row per curve
        self._owner = np.zeros(0, int)                                    # its name's index

    def __len__(self):
        return len(self._names)

    @property
    def names(self) -> list[str]:
        return list(self._names)

    @property
    def rows(self) -> int:
        """How many curves the index holds (a name of K renditions holds K)."""
        return len(self._owner)

    def signatures_of(self, demo: np.ndarray) -> np.ndarray:
        """(prefixes, points) complex signatures of ``demo``'s prefixes."""
        demo = np.asarray(demo, float)
        s = arc_length(demo)
        out = np.empty((self.prefixes, self.points), complex)
        for i, f in enumerate(np.arange(1, self.prefixes + 1) / self.prefixes):
            end = max(int(np.searchsorted(s, f * s[-1])) + 1, 2)
            out[i] = signature(demo[:end], self.points)
        return out

    def add(self, name: str, demo, signatures: np.ndarray | None = None) -> None:
        """Index ``demo`` (T, 2), or a list of curves, under ``name`` (replacing what it held).
        ``signatures``: their :meth:`signatures_of`, (prefixes, points) or (curves, prefixes,
        points), when already computed."""
        if signatures is None:
            several = isinstance(demo, (list, tuple)) and len(demo) and np.ndim(demo[0]) == 2
            curves = list(demo) if several else [demo]
            signatures = np.stack([self.signatures_of(c) for c in curves])
        sig = np.asarray(signatures, complex)
        if sig.ndim == 2:
            sig = sig[None]
        if sig.ndim != 3 or sig.shape[1:] != (self.prefixes, self.points) or not len(sig):
            raise ValueError(f"index signatures must be (curves, {self.prefixes}, {self.points}), "
                             f"got {sig.shape}")
        if name not in self._names:
            self._names.append(name)
            self._sigs = np.concatenate([self._sigs, sig])
            self._owner = np.concatenate([self._owner, np.full(len(sig), len(self._names) - 1)])
            return
        i = self._names.index(name)        # replaced where it stands: the names keep their order
        rows = np.flatnonzero(self._owner == i)
        if len(rows) == len(sig):
            self._sigs[rows] = sig
            return
        lo, hi = rows[0], rows[-1] + 1
        self._sigs = np.concatenate([self._sigs[:lo], sig, self._sigs[hi:]])
        self._owner = np.concatenate([self._owner[:lo], np.full(len(sig), i), self._owner[hi:]])

    def remove(self, name: str) -> None:
        i = self._names.index(name)
        del self._names[i]
        keep = self._owner != i
        self._sigs = self._sigs[keep]
        self._owner = self._owner[keep] - (self._owner[keep] > i)

    def rename(self, old: str, new: str) -> None:
        self._names[self._names.index(old)] = new

    def match(self, prompt: np.ndarray) -> np.ndarray:
        """(len,) each name's best |⟨u, v⟩| over its curves' prefixes (1: a perfect
        similarity fit)."""
        u = signature(np.asarray(prompt, float), self.points)
        best = np.abs(self._sigs.conj() @ u).max(axis=1)
        if len(best) == len(self._names):   # one curve a name (rows in name order)
            return best
        out = np.full(len(self._names), -np.inf)
        np.maximum.at(out, self._owner, best)
        return out

    def query(self, prompt: np.ndarray, k: int) -> list[str]:
        """The ``k`` names whose prefixes fit ``prompt`` best, best first."""
        m = self.match(prompt)
        k = min(int(k), len(m))
        top = np.argpartition(-m, k - 1)[:k]
        return [self._names[i] for i in top[np.argsort(-m[top])]]

    def state(self) -> dict:
        """The index as plain data: ``owners`` (rows,) names each row's name; it is left out
        when every name holds one curve (the format of an index of one curve a name)."""
        st = {"points": self.points, "prefixes": self.prefixes, "names": list(self._names),
              "signatures": np.stack([self._sigs.real, self._sigs.imag], axis=-1)}
        if self.rows != len(self._names):
            st["owners"] = self._owner.tolist()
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
        index._names, index._sigs, index._owner = list(state["names"]), sig, owners
        return index


__all__ = ["SignatureIndex", "signature"]
