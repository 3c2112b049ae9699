"""Procrustes alignment over demo windows, with tempo and pace priors.
"""

from __future__ import annotations

import functools
import weakref

import numpy as np

from p2a.alignment.base import Alignment, AlignmentStrategy
from p2a.geometry.paths import arc_length, arc_length_resample, path_length
from p2a.geometry.similarity import Similarity
from p2a.validation import positive, positive_int

#: id(demo) -> (weakref to it, its shape, its bytes, arc_length(demo), {min_length: (prefix
#: lengths that move, their key)}) of float64 demos: a library's demos are aligned against
#: every prompt, their arc lengths computed once. An entry leaves with its array (the
#: weakref's callback), answers only for that very array (identity) with the same shape and
#: contents (bytes), and holds read-only arrays, so it never answers for another or a
#: changed array.
_ARCS: dict[int, tuple] = {}


def _forget(key: int, ref) -> None:
    entry = _ARCS.get(key)
    if entry is not None and entry[0] is ref:
        del _ARCS[key]


def _demo_arcs(demo, min_length: int) -> tuple[np.ndarray, np.ndarray, tuple | None]:
    """``(arc_length(demo), its prefix lengths from min_length that move, key)``, cached per
    array (:data:`_ARCS`; computed afresh for anything but a float64 ndarray); ``key`` is
    ``(len(demo), first, last)`` where the lengths are every one from first to last (what
    they are then is that key's alone), else None."""
    if type(demo) is not np.ndarray or demo.dtype != np.float64:
        return (*_prefix_lengths(arc_length(demo), len(demo), min_length), None)
    key, raw = id(demo), demo.tobytes()
    entry = _ARCS.get(key)
    if (entry is None or entry[0]() is not demo or entry[1] != demo.shape
            or entry[2] != raw):
        s = arc_length(demo)
        s.flags.writeable = False
        entry = (weakref.ref(demo, functools.partial(_forget, key)), demo.shape, raw, s, {})
        _ARCS[key] = entry
    s, by_min = entry[3], entry[4]
    found = by_min.get(min_length)
    if found is None:
        lengths = _prefix_lengths(s, len(demo), min_length)[1]
        lengths.flags.writeable = False
        first, last = (int(lengths[0]), int(lengths[-1])) if len(lengths) else (1, 0)
        key = (len(demo), first, last) if len(lengths) and last - first + 1 == len(lengths) else None
        found = by_min[min_length] = (lengths, key)
    return (s, *found)


def _prefix_lengths(s: np.ndarray, n: int, min_length: int) -> tuple[np.ndarray, np.ndarray]:
    lengths = np.arange(min(min_length, n), n + 1)
    return s, lengths[s[lengths - 1] > 0]


def _segment_argmin(values: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Per segment of ``values`` (consecutive, ``counts`` long each), the index in ``values``
    of its first smallest value (a NaN first, as ``np.argmin`` of each slice answers)."""
    if not len(counts):
        return np.zeros(0, dtype=np.intp)
    if not counts.all():
        raise ValueError("attempt to get argmin of an empty sequence")
    starts = np.cumsum(counts) - counts
    low = np.repeat(np.minimum.reduceat(values, starts), counts)   # NaN where one is
    hit = values == low
    nan = np.isnan(low)
    if nan.any():
        hit |= nan & np.isnan(values)
    idx = np.flatnonzero(hit)
    return idx[np.searchsorted(idx, starts)]


class _PlanarFits:
    """Least-squares similarities of many planar candidates onto one prompt, in closed form:
    in complex numbers ``a = Σ conj(u) z / Σ |u|²`` for centred candidate points u and
    prompt points z (scale |a|, angle arg a)."""

    #: candidate points (C · m) fitted at once: a block's arrays (under 128 KiB) stay below
    #: glibc's mmap threshold, so they reuse heap memory instead of faulting in fresh pages
    #: (whole-batch temporaries of ~1 MiB cost a 30-skill classify of K = 3 a third of its time)
    BLOCK = 6144

    def __init__(self, z: np.ndarray):
        self.z = z[:, 0] + 1j * z[:, 1]
        self.z_mean = self.z.mean()
        self.zc = self.z - self.z_mean
        self._zz = np.sum(np.abs(self.zc) ** 2)
        if self._zz <= 0:
            raise ValueError("prompt does not move")

    def fit_all(self, resampled, n: int, m: int) -> np.ndarray:
        """The relative residuals (n,) of the n candidates of m points each, ``resampled(rows)``
        -> candidates ``rows`` (a slice) as (len, m, 2), fitted a block of rows at a time (each
        row's arithmetic as if all were fitted at once); keeps the fits for :meth:`similarity`
        and :meth:`mean_distances`."""
        rows = max(1, self.BLOCK // m)
        parts = [self._fit_block(resampled(slice(lo, lo + rows))) for lo in range(0, max(n, 1), rows)]
        self.u_mean, self.a, self.dist = (np.concatenate([p[k] for p in parts]) for k in (1, 2, 3))
        return np.concatenate([p[0] for p in parts])

    def _fit_block(self, u: np.ndarray):
        """Candidates ``u`` (C, m, 2) -> relative residuals (C,), their means, a and mean
        distances of corresponding points."""
        u = u[..., 0] + 1j * u[..., 1]
        u_mean = u.mean(axis=1)
        uc = u - u_mean[:, None]
        a = np.sum(np.conj(uc) * self.zc, axis=1) / np.sum(np.abs(uc) ** 2, axis=1)
        dist = np.abs(self.zc - a[:, None] * uc)
        res = np.sum(dist ** 2, axis=1) / self._zz
        return np.sqrt(np.maximum(res, 0.0)), u_mean, a, dist.mean(axis=1)

    def similarity(self, i: int) -> Similarity:
        a = self.a[i]
        shift = self.z_mean - a * self.u_mean[i]
        return Similarity._planar(float(np.abs(a)), float(np.angle(a)),
                                  np.array([shift.real, shift.imag]))

    def mean_distances(self, idx: np.ndarray) -> np.ndarray:
        """The mean distance of corresponding points (len(idx),) of the candidates ``idx``."""
        return self.dist[idx]
class _SpatialFits:
    """Least-squares similarities (rotation, no reflection) of many candidates in space onto
    one prompt: Umeyama's closed form, one SVD of the 3x3 cross-covariance per candidate
    (S. Umeyama, IEEE TPAMI 13(4), 1991)."""

    def __init__(self, z: np.ndarray):
        self.z_mean = z.mean(axis=0)
        self.zc = z - self.z_mean
        if np.sum(self.zc ** 2) <= 0:
            raise ValueError("prompt does not move")

    def fit_all(self, resampled, n: int, m: int) -> np.ndarray:
        """:meth:`fit` of all n candidates of m points, ``resampled(slice(None))``."""
        return self.fit(resampled(slice(None)))

    def fit(self, u: np.ndarray) -> np.ndarray:
        """Candidates ``u`` (C, m, 3) -> relative residuals (C,)."""
        self.u_mean = u.mean(axis=1)
        uc = u - self.u_mean[:, None, :]
        cov = np.einsum("mi,cmj->cij", self.zc, uc)               # Σ z uᵀ per candidate
        U, S, Vt = np.linalg.svd(cov)
        flip = np.ones((len(u), 3))
        flip[:, 2] = np.sign(np.linalg.det(U @ Vt))
        flip[flip == 0] = 1.0
        self.R = U @ (flip[:, :, None] * Vt)
        self.scale = np.sum(S * flip, axis=1) / np.maximum(np.sum(uc ** 2, axis=(1, 2)), 1e-300)
        self.err = self.zc - self.scale[:, None, None] * np.einsum("cij,cmj->cmi", self.R, uc)
        return np.sqrt(np.sum(self.err ** 2, axis=(1, 2)) / np.sum(self.zc ** 2))

    def similarity(self, i: int) -> Similarity:
        scale = max(float(self.scale[i]), 1e-300)
        return Similarity(scale, self.R[i], self.z_mean - scale * self.R[i] @ self.u_mean[i])

    def mean_distances(self, idx: np.ndarray) -> np.ndarray:
        """The mean distance of corresponding points (len(idx),) of the candidates ``idx``."""
        return np.linalg.norm(self.err[idx], axis=2).mean(axis=1)
class ProcrustesAlignment(AlignmentStrategy):
    """Similarity from the best-matching demonstration prefix (Umeyama, no reflection; 2-D
    and 3-D; :class:`ReflectingAlignment` allows reflections).

    With ``pace_range`` ρ only prefixes of k/ρ … k·ρ samples are candidates for a k-sample
    prompt: a tempo prior for prompts sampled in time (20 Hz streams), which keeps a short,
    featureless prefix blown up many times from matching a long prompt; ``pace_weight`` w
    adds w·log²(L/k) to the residual of a prefix of L samples. With ``tempo_range`` τ ≥ ρ,
    prefixes of k/τ … k·τ samples are candidates too, for a prompt drawn at another pace, but
    one outside k/ρ … k·ρ must earn it: its residual counts ``tempo_factor`` times, plus the
    penalty at the range's edge, w·log²ρ. A featureless prompt, which fits many lengths about
    equally, so keeps a length near its own, and a shaped one drawn twice as fast still finds
    its prefix.

    With ``relative_pace`` c the tempo prior is *relative* instead, and pace drops out of the
    comparison: a prefix of L samples is fitted by (its residual + :attr:`PACE_FLOOR`) ×
    (1 + c·log²(L/k)), with no
    additive term and no ``tempo_factor``, and the ranking score (:attr:`Alignment.score`)
    is the residual alone. The shapes are compared by arc length, so a time
    reparametrisation of the prompt (drawn 0.25× or 4× as fast, or at a pace that changes
    along the stroke) changes nothing but k; a factor on the residual leaves an exact match
    exact at any pace and only breaks near-ties — a featureless prompt still keeps a length
    near its own. Candidates lie within ``tempo_range`` (else ``pace_range``) of k.

    The prompt and every candidate demo prefix are resampled by arc length to the same
    ``points`` samples; for each prefix the least-squares similarity has a closed form (in
    complex numbers, ``a = Σ conj(u) z / Σ |u|²`` for centred demo points u and prompt points
    z; in space one SVD each, :class:`_SpatialFits`); the prefix with the smallest relative
    residual wins. Vectorised over all prefixes.

    >>> from p2a.geometry import rotation
    >>> demo = np.c_[np.linspace(0, 1, 60), np.sin(np.linspace(0, 4, 60))]
    >>> a = ProcrustesAlignment().align(demo, 3 * demo[:25] @ rotation(1.0).T)
    >>> a.matched_length, round(a.transform.scale, 6), round(a.transform.angle, 6)
    (25, 3.0, 1.0)
    """

    name = "procrustes"
    #: the relative tempo prior's residual floor: prefixes that all fit a featureless prompt
    #: exactly (a straight stroke) are still told apart by their length
    PACE_FLOOR = 1e-3

    def __init__(self, points: int = 64, min_length: int = 3, stride: int = 4,
                 pace_range: float | None = None, pace_weight: float = 0.0,
                 segments: bool = False, start_weight: float = 0.0, start_penalty: float = 0.0,
                 coarse_points: int | None = None, start_stride: int | None = None,
                 refine_top: int | None = None, start_factor: float = 1.0,
                 tempo_range: float | None = None, tempo_factor: float = 2.0,
                 relative_pace: float | None = None):
        self.points = positive_int(points, "procrustes points", minimum=3)
        self.coarse_points = (self.points if coarse_points is None
                              else positive_int(coarse_points, "coarse_points", minimum=3))
        self.start_stride = None if start_stride is None else positive_int(start_stride, "start_stride")
        self.refine_top = None if refine_top is None else positive_int(refine_top, "refine_top")
        self.min_length = positive_int(min_length, "min_length", minimum=2)
        self.stride = positive_int(stride, "stride")
        if pace_range is not None and positive(pace_range, "pace_range") < 1:
            raise ValueError(f"pace_range must be >= 1, got {pace_range!r}")
        self.pace_range = None if pace_range is None else float(pace_range)
        self.pace_weight = float(pace_weight)
        if not np.isfinite(self.pace_weight) or self.pace_weight < 0:
            raise ValueError(f"pace_weight must be >= 0, got {pace_weight!r}")
        self.segments = bool(segments)
        self.start_weight = float(start_weight)
        if not np.isfinite(self.start_weight) or self.start_weight < 0:
            raise ValueError(f"start_weight must be >= 0, got {start_weight!r}")
        self.start_penalty = float(start_penalty)
        if not np.isfinite(self.start_penalty) or self.start_penalty < 0:
            raise ValueError(f"start_penalty must be >= 0, got {start_penalty!r}")
        self.start_factor = float(start_factor)
        if not np.isfinite(self.start_factor) or self.start_factor < 1:
            raise ValueError(f"start_factor must be >= 1, got {start_factor!r}")
        self.tempo_range = None if tempo_range is None else positive(tempo_range, "tempo_range")
        if self.tempo_range is not None and (self.pace_range is None
                                             or self.tempo_range < self.pace_range):
            raise ValueError(f"tempo_range needs a pace_range and must be >= it, got "
                             f"tempo_range={tempo_range!r}, pace_range={pace_range!r}")
        self.tempo_factor = float(tempo_factor)
        if not np.isfinite(self.tempo_factor) or self.tempo_factor < 1:
            raise ValueError(f"tempo_factor must be >= 1, got {tempo_factor!r}")
        if relative_pace is not None:
            relative_pace = float(relative_pace)
            if not np.isfinite(relative_pace) or relative_pace < 0:
                raise ValueError(f"relative_pace must be >= 0 (or None), got {relative_pace!r}")
            if self.pace_weight:
                raise ValueError("relative_pace replaces the additive pace_weight: set one of them")
        self.relative_pace = relative_pace

    def _paced(self, lengths: np.ndarray, k: int) -> np.ndarray:
        """Prefix lengths within a factor ``pace_range`` (``tempo_range`` when set) of the
        prompt's k samples (a prompt sampled in time at the demo's rate and drawn at up to that
        many times its tempo); the nearest length if none is."""
        if self.pace_range is None:
            return lengths
        reach = self.pace_range if self.tempo_range is None else self.tempo_range
        keep = lengths[(lengths >= k / reach) & (lengths <= k * reach)]
        if len(keep):
            return keep
        return lengths[[int(np.argmin(np.abs(np.log(lengths / k))))]]

    def _prompt(self, prompt, points: int | None = None) -> _PlanarFits | _SpatialFits:
        """The least-squares fitter for ``prompt`` resampled to ``points`` (default
        ``self.points``) samples by arc length: closed form in complex numbers in the plane,
        Umeyama's SVD in space."""
        z = arc_length_resample(prompt, self.points if points is None else points)
        return (_PlanarFits if z.shape[1] == 2 else _SpatialFits)(z)

    def _fit(self, xy, s, fits, ends, points: int | None = None):
        """Fit every segment from arc position ``starts`` to ``stops`` (``ends``) of the
        polyline ``xy`` (parametrised by ``s``), each resampled to ``points`` samples (default
        ``self.points``; the prompt in ``fits`` has as many), onto the prompt held by
        ``fits``; returns the relative residuals (C,)."""
        starts, stops = ends
        m = self.points if points is None else points
        grid = np.linspace(0.0, 1.0, m)[None, :]
        columns = [np.ascontiguousarray(xy[:, j]) for j in range(xy.shape[1])]

        def resampled(rows):
            u_arc = starts[rows, None] + (stops[rows] - starts[rows])[:, None] * grid
            return np.stack([np.interp(u_arc.ravel(), s, col).reshape(u_arc.shape)
                             for col in columns], axis=-1)

        return fits.fit_all(resampled, len(starts), m)

    def _lengths(self, demo):
        s = arc_length(demo)
        lengths = np.arange(min(self.min_length, len(demo)), len(demo) + 1)
        return s, lengths[s[lengths - 1] > 0]

    def scores(self, demo: np.ndarray, prompt: np.ndarray):
        """Residual for every candidate prefix length; returns ``(lengths, residuals)``."""
        fits = self._prompt(prompt)
        s, lengths = self._lengths(demo)
        return lengths, self._fit(demo, s, fits, (np.zeros(len(lengths)), s[lengths - 1]))

    def align(self, demo: np.ndarray, prompt: np.ndarray) -> Alignment:
        return self.align_many([demo], prompt)[0]

    def align_many(self, demos: list[np.ndarray], prompt: np.ndarray) -> list[Alignment]:
        """Align ``prompt`` to each of ``demos`` in one batch (a skill library's classify).

        All demos are laid end to end on one arc-length axis, so a single interpolation serves
        every candidate of every demo. A candidate is a demo segment (start, length): starts
        at 0 only, unless ``segments`` — then any start, with ``start_weight`` × (start ÷ demo
        length) + ``start_penalty`` (for any start > 0) added to the objective: a prior for
        prompts that begin where the demo did. ``start_factor`` is a prior for ranking demos
        only (:attr:`Alignment.score`): a segment that starts after the demo's start counts
        its residual that many times, so another skill's segment must fit clearly better than
        a skill's own start to outrank it; the continuation still follows the segment that
        fits best.
        Coarse-to-fine: every ``stride``-th length (and every ``start_stride``-th start,
        default ``stride``), resampled to ``coarse_points``, then every one around the three
        best coarse candidates of each demo (the residual varies smoothly with both) — of
        each of the ``refine_top`` demos whose coarse best is best (default: all); every other
        demo keeps its coarse best, fitted once more at full resolution. With ``coarse_points``
        below ``points`` the refined candidates are ranked at coarse resolution too, and only
        each demo's 8 best are fitted at full resolution."""
        fits = self._prompt(prompt)
        coarse_fits = fits if self.coarse_points == self.points else self._prompt(
            prompt, self.coarse_points)
        k_prompt = len(prompt)
        spaces, arcs = self._laid_out(demos, k_prompt)
        xy, sizes = np.concatenate(demos), np.array([len(d) for d in demos], dtype=np.int64)
        firsts = np.cumsum(sizes) - sizes     # each demo's first sample in xy and arcs

        def fit(cands, fitter=fits, points=None):
            counts = [len(ci) for ci in cands]
            c = np.concatenate(cands)
            first = np.repeat(firsts, counts)   # a demo's arc positions: its own s + offset
            starts, stops = arcs[first + c[:, 0]], arcs[first + c.sum(1) - 1]
            res = residual = self._paced_fit(self._fit(xy, arcs, fitter, (starts, stops), points),
                                             c, k_prompt)
            if self.pace_weight:  # tempo prior: penalise segments far from the prompt's pace
                res = res + self._pace_penalty(c, k_prompt)
            elif self.relative_pace:   # relative tempo prior: breaks near-ties only
                res = (res + self.PACE_FLOOR) * (1.0 + self.relative_pace * np.log(c[:, 1] / k_prompt) ** 2)
            if self.start_weight:
                res = res + self.start_weight * c[:, 0] / np.repeat(sizes, counts)
            if self.start_penalty:  # a start of its own is one more degree of freedom
                res = res + self.start_penalty * (c[:, 0] > 0)
            if self.start_factor == 1.0:   # ranking = fitting: the same array, sorted once
                return res, res
            return res, res + (self.start_factor - 1.0) * residual * (c[:, 0] > 0)

        if self.stride > 1 or self.coarse_points != self.points:
            cands = self._coarse_to_fine(spaces, functools.partial(
                fit, fitter=coarse_fits, points=self.coarse_points), k_prompt)
        else:
            cands = [self._candidates(*space) for space in spaces]
        return self._alignments(cands, *fit(cands), fits, sizes, path_length(prompt), k_prompt)

    def _laid_out(self, demos: list, k_prompt: int) -> tuple[list, np.ndarray]:
        """Per demo its space (n, prefix lengths paced for a k-sample prompt; demos of the same
        lengths share one), and the arc positions of all demos end to end on one axis, each
        after the last one's end + 1."""
        spaces, offset, arcs, alike = [], 0.0, [], {}
        for d in demos:
            s, lengths, key = _demo_arcs(d, self.min_length)
            space = alike.get(key)
            if space is None:
                space = (len(d), self._paced(lengths, k_prompt))
                if key is not None:
                    alike[key] = space
            spaces.append(space)
            arcs.append(s + offset)
            offset += s[-1] + 1.0
        return spaces, np.concatenate(arcs)

    def _coarse_to_fine(self, spaces: list, coarse_fit, k_prompt: int) -> list:
        """Per demo, the candidates left for the fit at full resolution (:meth:`align_many`):
        the coarse grid (pruned by the tempo prior for segments), refined around its best,
        and with ``coarse_points`` below ``points`` only the 8 best of those at coarse
        resolution. ``coarse_fit(cands) -> (res, ranked)`` fits at coarse resolution;
        ``spaces``: per demo (n, paced lengths)."""
        made = {}       # demos that share their space (align_many) share their coarse grid
        for space in spaces:
            if id(space) not in made:
                made[id(space)] = self._coarse(*space)
        coarse = [made[id(space)] for space in spaces]
        if self.segments and self.pace_weight > 0:
            coarse, res, ranked = self._pruned(coarse, coarse_fit, k_prompt)
        else:
            res, ranked = coarse_fit(coarse)
        cands = self._refined(coarse, res, ranked, spaces)
        if self.coarse_points != self.points:   # the refined ones at coarse resolution
            cands = self._best_of(cands, *coarse_fit(cands), 8)
        return cands

    def _pace_penalty(self, cands: np.ndarray, k_prompt: int) -> np.ndarray:
        """The tempo prior's term (C,) of candidates (C, 2) (start, length) for a k-sample
        prompt: ``pace_weight`` × log(length ÷ k)², held at its value at ``pace_range``'s edge
        beyond it when ``tempo_range`` admits such lengths."""
        pace = np.log(cands[:, 1] / k_prompt) ** 2
        if self.tempo_range is not None:
            pace = np.minimum(pace, np.log(self.pace_range) ** 2)
        return self.pace_weight * pace

    def _paced_fit(self, residual: np.ndarray, cands: np.ndarray, k_prompt: int) -> np.ndarray:
        """Residuals (C,) of candidates (C, 2) as they count: ``tempo_factor`` times for a
        length outside ``pace_range`` that ``tempo_range`` admits."""
        if self.tempo_range is None or self.relative_pace is not None:
            return residual
        outside = np.abs(np.log(cands[:, 1] / k_prompt)) > np.log(self.pace_range)
        return np.where(outside, self.tempo_factor * residual, residual)

    def _alignments(self, cands: list, res, ranked, fits, n_demos: list, length: float,
                    k_prompt: int) -> list[Alignment]:
        """Per demo, the :class:`Alignment` of its best-fitting candidate (lowest ``res``,
        all demos end to end), scored by its best-ranked one (lowest ``ranked``): the two
        differ only where ``start_factor`` makes the demo's own start outrank the segment
        that fits best."""
        counts = np.array([len(c) for c in cands], dtype=np.intp)
        best = _segment_argmin(res, counts)
        top = best if ranked is res else _segment_argmin(ranked, counts)
        every = np.concatenate(cands)
        residual = fits.mean_distances(best) / length          # every demo's at once
        at_top = np.where(top == best, residual, fits.mean_distances(top) / length)
        scores = self._scores(at_top, every[top], np.asarray(n_demos), k_prompt)
        out = []
        for d, (i, (start, L)) in enumerate(zip(best.tolist(), every[best].tolist())):
            T = fits.similarity(i)
            out.append(Alignment(T, float(residual[d]), L, {
                "objective": float(res[i]),
                "alignment": self.name, "matched_length": L, "matched_start": start,
                "scale": T.scale, **({"heading_demo": 0.0, "heading_prompt": T.angle}
                                     if T.dim == 2 else {})}, start, float(scores[d])))
        return out

    def _scores(self, residual: np.ndarray, cands: np.ndarray, n_demo: np.ndarray,
                k_prompt: int) -> np.ndarray:
        """Candidates (C, 2) (start, length)'s ranking scores (C,): each ``residual`` (mean
        distance ÷ the prompt's path length; × ``tempo_factor`` outside ``pace_range``,
        × ``start_factor`` after the demo's start) plus the priors (``n_demo``: its demo's
        samples)."""
        start = cands[:, 0]
        return (self._paced_fit(residual, cands, k_prompt)
                * np.where(start > 0, self.start_factor, 1.0)
                + self._pace_penalty(cands, k_prompt)
                + self.start_weight * start / n_demo + self.start_penalty * (start > 0))

    def _starts(self, n: int) -> np.ndarray:
        return np.arange(n) if self.segments else np.zeros(1, int)

    @staticmethod
    def _grid(starts: np.ndarray, lengths: np.ndarray, n: int) -> np.ndarray:
        """(C, 2) (start, length) pairs of ``starts`` × ``lengths`` that fit in ``n`` samples,
        start-major (ascending starts, then lengths)."""
        grid = np.stack(np.meshgrid(starts, lengths, indexing="ij"), axis=-1).reshape(-1, 2)
        return grid[grid.sum(axis=1) <= n]

    def _candidates(self, n: int, lengths: np.ndarray) -> np.ndarray:
        """(C, 2) every candidate (start, length) pair on a demo of ``n`` samples."""
        return self._grid(self._starts(n), lengths, n)

    def _coarse(self, n: int, lengths: np.ndarray) -> np.ndarray:
        """Every ``stride``-th length (when there are more than 8 strides of them) and every
        ``start_stride``-th start (default ``stride``) of the candidates; all if that leaves
        none."""
        keep = lengths if len(lengths) <= 8 * self.stride else lengths[::self.stride]
        if not self.segments:   # prefixes: start 0 with each kept length (no grid to build)
            chosen = keep[keep <= n]
            if not len(chosen):
                chosen = lengths[lengths <= n]
            return np.column_stack([np.zeros(len(chosen), int), chosen])
        starts = self._starts(n)
        coarse = self._grid(starts[starts % (self.start_stride or self.stride) == 0], keep, n)
        return coarse if len(coarse) else self._candidates(n, lengths)

    def _pruned(self, coarse: list, fit, k_prompt: int):
        """The coarse candidates that can still be among their demo's three best (by fitting
        and by ranking objective), and both objectives, all demos end to end.

        Every objective is at least its candidate's tempo penalty. So the third of each demo's
        candidates nearest the prompt's pace is fitted first, and of the rest only those whose
        penalty is below both third-best objectives found, and every prefix (the refinement
        always keeps a demo's best prefix), are fitted at all. :meth:`_refined` sees the same
        three best of each demo; 38 % of the coarse candidates were never fitted (30 dev-half
        prompts against the 26 LASA skills, ``GeoGP("segments")``), and a 30-skill classify
        took 24–27 ms instead of 39–40 ms (/tmp script, 2-core Xeon)."""
        made = {}     # demos that share their coarse grid share its penalties and first third
        for c in coarse:
            if id(c) not in made:
                p = self._pace_penalty(c, k_prompt)
                made[id(c)] = p, (p <= np.partition(p, len(p) // 3)[len(p) // 3] if len(p) else p > 0)
        pens = [made[id(c)][0] for c in coarse]
        first = [made[id(c)][1] for c in coarse]
        res1, ranked1 = fit([c[m] for c, m in zip(coarse, first)])
        bounds = np.cumsum([0] + [int(m.sum()) for m in first])
        later = []
        for i, (c, p, m) in enumerate(zip(coarse, pens, first)):
            r, q = res1[bounds[i]:bounds[i + 1]], ranked1[bounds[i]:bounds[i + 1]]
            bar = max(np.partition(r, 2)[2], np.partition(q, 2)[2]) if len(r) >= 3 else np.inf
            later.append(~m & ((p <= bar) | (c[:, 0] == 0)))
        res2, ranked2 = fit([c[m] for c, m in zip(coarse, later)])
        kept, res, ranked, k1, k2 = [], [], [], 0, 0
        for c, m1, m2 in zip(coarse, first, later):   # both parts back in the demo's order
            keep = m1 | m2
            n1, n2 = int(m1.sum()), int(m2.sum())
            r, q = np.empty(len(c)), np.empty(len(c))
            r[m1], q[m1] = res1[k1:k1 + n1], ranked1[k1:k1 + n1]
            r[m2], q[m2] = res2[k2:k2 + n2], ranked2[k2:k2 + n2]
            k1, k2 = k1 + n1, k2 + n2
            kept.append(c[keep])
            res.append(r[keep])
            ranked.append(q[keep])
        res = np.concatenate(res)
        return kept, res, (res if ranked1 is res1 else np.concatenate(ranked))

    @staticmethod
    def _best_of(cands: list, res: np.ndarray, ranked: np.ndarray, keep: int) -> list:
        """Per demo, its ``keep`` candidates of lowest objective ``res`` and its ``keep`` of
        lowest ranking objective ``ranked`` (all demos end to end), in their original order."""
        out, k = [], 0
        for c in cands:
            if len(c) <= keep:    # all of them, in their order
                out.append(c)
                k += len(c)
                continue
            r, q, k = res[k:k + len(c)], ranked[k:k + len(c)], k + len(c)
            best = np.argsort(r, kind="stable")[:keep]
            if ranked is not res:
                best = np.union1d(best, np.argsort(q, kind="stable")[:keep])
            out.append(c[np.sort(best)])
        return out

    def _around(self, start: int, length: int, n: int, lengths: np.ndarray) -> np.ndarray:
        """The candidates whose start is within the coarse start spacing ``ds`` of ``start``
        and whose end is within ``ds`` + ``stride`` of ``start + length``: both ends of the
        segment free to move as far as the coarse grid lies apart (segments only; prefixes are
        refined by one mask in :meth:`_refined`)."""
        ds = self.start_stride or self.stride
        starts = np.arange(max(start - ds, 0), min(start + ds, n - 1) + 1)
        reach = 2 * ds + self.stride
        grid = self._grid(starts, lengths[np.abs(lengths - length) <= reach], n)
        return grid[np.abs(grid.sum(axis=1) - (start + length)) <= ds + self.stride]

    def _refined(self, coarse: list, res: np.ndarray, ranked: np.ndarray, spaces: list) -> list:
        """Per demo, the candidates near (:meth:`_around`) its three best ``coarse`` ones,
        its three best-ranked ones where they differ (``start_factor``), and its best prefix
        when segments are searched, for the ``refine_top`` demos whose coarse best ranks
        best; every other demo keeps only its coarse best (and its best-ranked one).
        ``res``, ``ranked``: the coarse objectives and ranking objectives, all demos end to
        end; ``spaces``: per demo (n, paced lengths)."""
        counts = np.array([len(c) for c in coarse], dtype=np.intp)
        bounds = np.concatenate([[0], np.cumsum(counts)])
        low = _segment_argmin(res, counts)                       # each demo's, in res
        low_rank = low if ranked is res else _segment_argmin(ranked, counts)
        bests = ranked[low_rank]      # each demo's smallest ranking objective (NaN first)
        top = set(np.argsort(bests)[: self.refine_top or len(coarse)].tolist())
        refined = []
        for i, (c, (n, lengths)) in enumerate(zip(coarse, spaces)):
            if i not in top:                      # not a contender: its coarse best only
                refined.append(c[sorted({int(low[i] - bounds[i]), int(low_rank[i] - bounds[i])})])
                continue
            r, rank = res[bounds[i]:bounds[i + 1]], ranked[bounds[i]:bounds[i + 1]]
            best = np.argsort(r)[:3]
            best = c[best if ranked is res else np.union1d(best, np.argsort(rank)[:3])]
            if not self.segments:   # prefixes: the lengths near the best, in one mask
                fit_in = lengths[lengths <= n]
                near = np.abs(fit_in[:, None] - best[None, :, 1]).min(axis=1) <= self.stride
                refined.append(np.column_stack([np.zeros(int(near.sum()), int), fit_in[near]]))
                continue
            prefix = c[:, 0] == 0
            if prefix.any():  # and the best prefix, always
                best = np.vstack([best, c[prefix][np.argmin(r[prefix])]])
            near = [self._around(int(b0), int(b1), n, lengths) for b0, b1 in best]
            refined.append(np.unique(np.concatenate(near), axis=0))
        return refined


def mirror(dim: int) -> Similarity:
    """The mirror of d-space (d = 2 or 3) that :class:`ReflectingAlignment` tries: the last
    coordinate negated (y → −y in the plane, z → −z in space), an improper similarity."""
    return Similarity(1.0, np.diag([1.0] * (dim - 1) + [-1.0]), reflection=True)


class ReflectingAlignment(AlignmentStrategy):
    """Another strategy (``base``, e.g. :class:`ProcrustesAlignment`) allowed improper
    similarities too: each demo is aligned with the prompt and with the prompt mirrored
    (:func:`mirror`), and the better of the two (lower :attr:`Alignment.score`; the proper
    one on a tie) is kept. A mirrored fit's transform is the mirror after the base's fit
    (demo frame → prompt frame, determinant −1, ``reflection`` True) and its ``info`` says
    ``"reflected": True``; residual, score and matched segment are the base's for the
    mirrored prompt, so they mean what they mean for a proper fit. What
    ``GeoGP(reflections=True)`` aligns with; it costs the base's alignment twice.

    >>> demo = np.c_[np.linspace(0, 1, 60), np.sin(np.linspace(0, 4, 60))]
    >>> a = ReflectingAlignment(ProcrustesAlignment()).align(demo, 2 * demo[:25] * [1, -1])
    >>> a.transform.reflection, a.info["reflected"], a.residual < 1e-9
    (True, True, True)
    """

    def __init__(self, base: AlignmentStrategy):
        if not isinstance(base, AlignmentStrategy):
            raise ValueError(f"ReflectingAlignment wraps an AlignmentStrategy, got {base!r}")
        self.base = base
        self.name = base.name      # an instance's name: the class registers none of its own

    def align(self, demo: np.ndarray, prompt: np.ndarray) -> Alignment:
        return self.align_many([demo], prompt)[0]

    def align_many(self, demos: list[np.ndarray], prompt: np.ndarray) -> list[Alignment]:
        """Per demo of ``demos`` (each (T, d)), the better of the base's alignments of
        ``prompt`` (k, d) and of ``prompt`` mirrored."""
        prompt = np.asarray(prompt, dtype=np.float64)
        M = mirror(prompt.shape[1])
        proper = self.base.align_many(demos, prompt)
        mirrored = self.base.align_many(demos, M.apply(prompt))
        return [p if p.score <= m.score else _reflected(m, M) for p, m in zip(proper, mirrored)]


def _reflected(found: Alignment, M: Similarity) -> Alignment:
    """``found`` (an alignment with the mirrored prompt ``M``·prompt) as an alignment with the
    prompt itself: its transform followed by ``M`` (its own inverse)."""
    T = M.compose(found.transform)
    info = {**found.info, "reflected": True}
    if info.get("heading_prompt") is not None and T.dim == 2:   # the mirror y → −y negates it
        info["heading_prompt"] = -float(info["heading_prompt"])
    return Alignment(T, found.residual, found.matched_length, info, found.matched_start, found.score)


def fit_points(source: np.ndarray, target: np.ndarray) -> tuple[Similarity, np.ndarray]:
    """The least-squares similarity (no reflection) mapping the points ``source`` (n, d) onto
    their counterparts ``target`` (n, d), by the closed forms of :class:`ProcrustesAlignment`
    (complex numbers in the plane, Umeyama's SVD in space); returns it and the distances of
    corresponding points after the fit (n,); where ``source`` is a single point repeated, the
    translation alone. ``ValueError`` where ``target`` does not move.

    >>> from p2a.geometry import rotation
    >>> u = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]])
    >>> T, dist = fit_points(u, 2 * u @ rotation(0.5).T + 3)
    >>> round(T.scale, 9), round(T.angle, 9), float(dist.max()) < 1e-12
    (2.0, 0.5, True)
    """
    source, target = np.asarray(source, float), np.asarray(target, float)
    if not np.ptp(source, axis=0).max() > 0:    # a point: only the translation is determined
        T = Similarity.shift(target.mean(axis=0) - source[0])
        return T, np.linalg.norm(T.apply(source) - target, axis=1)
    fits = (_PlanarFits if target.shape[1] == 2 else _SpatialFits)(target)
    fits.fit_all(lambda rows: source[None][rows], 1, len(source))
    T = fits.similarity(0)
    return T, np.linalg.norm(T.apply(source) - target, axis=1)


__all__ = ["ProcrustesAlignment", "ReflectingAlignment", "mirror", "fit_points"]
