"""Similarity-invariant signatures of every skill's prefixes: which few skills a prompt could be.

Classifying a prompt aligns it with every skill (:class:`p2a.skills.library.SkillLibrary`), which grows
linearly with the library. The index narrows that to a few candidates first. A curve's
signature is its ``points`` samples at equal arc length, as complex numbers, centred and
scaled to unit norm: u. For two signatures the best rotation and scale of one onto the other
(Procrustes without reflection) leaves a residual of 1 − |⟨u, v⟩|², so |⟨u, v⟩| ranks
candidates exactly as a similarity-invariant fit of the resampled curves would, at the cost
of one complex dot product. Each skill holds the signatures of its prefixes at ``prefixes``
fractions of its arc length (the prompt covers an unknown part of the demo); a skill's match
is its best prefix.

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
    1/prefixes to 1)."""

    def __init__(self, points: int = 16, prefixes: int = 20):
        self.points = positive_int(points, "index points", minimum=3)
        self.prefixes = positive_int(prefixes, "index prefixes")
        self._names: list[str] = []
        self._sigs = np.zeros((0, self.prefixes, self.points), complex)

    def __len__(self):
        return len(self._names)

    @property
    def names(self) -> list[str]:
        return list(self._names)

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
        sig = self.signatures_of(demo) if signatures is None else np.asarray(signatures, complex)
        if sig.shape != (self.prefixes, self.points):
            raise ValueError(f"index signatures must be {(self.prefixes, self.points)}, got {sig.shape}")
        if name in self._names:
            self._sigs[self._names.index(name)] = sig
            return
        self._names.append(name)
        self._sigs = np.concatenate([self._sigs, sig[None]])

    def remove(self, name: str) -> None:
        i = self._names.index(name)
        del self._names[i]
        self._sigs = np.delete(self._sigs, i, axis=0)

    def rename(self, old: str, new: str) -> None:
        self._names[self._names.index(old)] = new

    def match(self, prompt: np.ndarray) -> np.ndarray:
        """(len,) each curve's best |⟨u, v⟩| over its prefixes (1: a perfect similarity fit)."""
        u = signature(np.asarray(prompt, float), self.points)
        return np.abs(self._sigs.conj() @ u).max(axis=1)

    def query(self, prompt: np.ndarray, k: int) -> list[str]:
        """The ``k`` names whose prefixes fit ``prompt`` best, best first."""
        m = self.match(prompt)
        k = min(int(k), len(m))
        top = np.argpartition(-m, k - 1)[:k]
        return [self._names[i] for i in top[np.argsort(-m[top])]]

    def state(self) -> dict:
        return {"points": self.points, "prefixes": self.prefixes, "names": list(self._names),
                "signatures": np.stack([self._sigs.real, self._sigs.imag], axis=-1)}

    @classmethod
    def from_state(cls, state: dict) -> SignatureIndex:
        index = cls(state["points"], state["prefixes"])
        sig = np.asarray(state["signatures"], float)
        sig = sig[..., 0] + 1j * sig[..., 1]
        if sig.shape != (len(state["names"]), index.prefixes, index.points):
            raise ValueError("index signatures do not match its names and sizes")
        index._names, index._sigs = list(state["names"]), sig
        return index


__all__ = ["SignatureIndex", "signature"]
