"""Planar similarity transforms, polar features about the first sample, start heading, and the
alignment strategies that find the similarity mapping a demonstration onto a prompt.

Everything here is equivariant by construction: moving, turning or scaling the prompt moves,
turns or scales the similarity found, and nothing else.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from p2a.validation import as_trajectory, positive, positive_int


def rotation(angle: float) -> np.ndarray:
    """2x2 rotation matrix for ``angle`` radians (counter-clockwise)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


@dataclass(frozen=True)
class Similarity:
    """``p -> scale * R(angle) @ p + translation`` on planar points.

    >>> T = Similarity(2.0, np.pi / 2, np.array([1.0, 0.0]))
    >>> T.apply(np.array([[1.0, 0.0]])).round(12)
    array([[1., 2.]])
    >>> np.allclose(T.inverse().apply(T.apply(np.eye(2))), np.eye(2))
    True
    """

    scale: float = 1.0
    angle: float = 0.0
    translation: np.ndarray = field(default_factory=lambda: np.zeros(2))

    def __post_init__(self):
        positive(self.scale, "scale")
        object.__setattr__(self, "translation", np.asarray(self.translation, dtype=np.float64))

    @property
    def matrix(self) -> np.ndarray:
        """The 2x2 linear part ``scale * R(angle)``."""
        return self.scale * rotation(self.angle)

    def apply(self, points) -> np.ndarray:
        """Map ``(N, 2)`` (or ``(2,)``) points."""
        pts = np.asarray(points, dtype=np.float64)
        return pts @ self.matrix.T + self.translation

    def inverse(self) -> Similarity:
        inv_scale = 1.0 / self.scale
        t = -inv_scale * rotation(-self.angle) @ self.translation
        return Similarity(inv_scale, -self.angle, t)

    def compose(self, other: Similarity) -> Similarity:
        """``self ∘ other``: apply ``other`` first."""
        return Similarity(
            self.scale * other.scale,
            self.angle + other.angle,
            self.apply(other.translation),
        )

    def as_dict(self) -> dict:
        return {"scale": float(self.scale), "angle": float(self.angle),
                "translation": [float(v) for v in self.translation]}


def path_length(points: np.ndarray) -> float:
    """Sum of segment lengths of a ``(T, d)`` polyline."""
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())


def arc_length(points: np.ndarray) -> np.ndarray:
    """Cumulative arc length ``(T,)`` of a ``(T, d)`` polyline, starting at 0."""
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])


def arc_length_resample(points: np.ndarray, n: int) -> np.ndarray:
    """Resample a ``(T, d)`` polyline to ``n`` points equally spaced along its length."""
    s = arc_length(points)
    if s[-1] <= 0:
        return np.repeat(points[:1], n, axis=0)
    keep = np.concatenate([[True], np.diff(s) > 0])  # repeated samples: interp needs rising s
    s, points = s[keep], points[keep]
    u = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(u, s, points[:, j]) for j in range(points.shape[1])], axis=1)


def start_heading(points: np.ndarray, samples: int = 3) -> float:
    """Direction (rad) of the mean chord from the first sample to the next ``samples`` samples.

    If those samples have not left the start yet (a pen that rests before it moves), more are
    taken until the mean chord is longer than 1e-6 of the path length, so the heading is
    defined whenever the trajectory moves at all.
    """
    total = path_length(points)
    if total <= 0:
        raise ValueError("cannot find a heading: the trajectory does not move")
    n = min(samples, len(points) - 1)
    while True:
        chord = (points[1:n + 1] - points[0]).mean(axis=0)
        if np.hypot(*chord) > 1e-6 * total or n >= len(points) - 1:
            return float(np.arctan2(chord[1], chord[0]))
        n += 1


def polar_features(points: np.ndarray, origin: np.ndarray, heading: float) -> tuple[np.ndarray, np.ndarray]:
    """Radius ``r`` and angle ``theta`` of ``points`` about ``origin``, the angle measured from
    ``heading`` (not from the x axis, which is what makes it rotation invariant).

    Returns ``(r, theta)``, each ``(T,)``. At the origin itself theta is 0 (the heading).
    """
    d = (points - origin) @ rotation(-heading).T
    r = np.hypot(d[:, 0], d[:, 1])
    theta = np.where(r > 0, np.arctan2(d[:, 1], d[:, 0]), 0.0)
    return r, theta


def wrap_angle(a):
    """Wrap angles to ``(-pi, pi]``."""
    return np.angle(np.exp(1j * np.asarray(a)))


# --------------------------------------------------------------------------------------------
# Alignment strategies: demo frame -> prompt frame
# --------------------------------------------------------------------------------------------

@dataclass
class Alignment:
    """What an alignment strategy found.

    ``transform`` maps the demonstration's frame onto the prompt's; ``residual`` is a
    scale-free misfit (0 for an exact moved prefix); the prompt corresponds to the
    ``matched_length`` demo samples from ``matched_start`` (0: a prefix) up to
    :attr:`matched_end`; ``info`` holds strategy details for plots.
    """

    transform: Similarity
    residual: float  # mean distance of corresponding points / the prompt's path length
    matched_length: int
    info: dict = field(default_factory=dict)
    matched_start: int = 0

    @property
    def matched_end(self) -> int:
        """Index after the last matched demo sample: where the continuation starts."""
        return self.matched_start + self.matched_length


class PaperAlignment:
    """The paper's alignment: rotation from the start headings, scale λ from checkpoints.

    Checkpoints are ``checkpoints`` demo samples evenly spaced in time. Checkpoint i (demo
    sample ǩ_i, angle θ̌_i about the demo's start, radius ř_i) counts as reached once the prompt
    has ǩ_i samples (the paper's C(t_k)); its prompt partner is the sample within
    ±``tolerance``·ǩ_i of ǩ_i whose angle (about the prompt's start, from its own heading) is
    closest to θ̌_i — the paper's use of the angle's invariance under scaling. λ is the mean of
    r/ř over the reached checkpoints whose ř is at least 5 % of the demo's largest radius.

    Fallback before the first checkpoint (or if none is usable): λ is the ratio of the prompt's
    radius at its last sample to the demo's radius at the same sample index, a one-point
    checkpoint at "now".

    >>> demo = np.c_[np.linspace(0, 1, 50), np.sin(np.linspace(0, 3, 50))]
    >>> a = PaperAlignment().align(demo, 2 * demo[:30] + 1)
    >>> round(a.transform.scale, 6)
    2.0
    """

    name = "paper"

    def __init__(self, heading_samples: int = 3, checkpoints: int = 10, tolerance: float = 0.25):
        self.heading_samples = positive_int(heading_samples, "heading_samples")
        self.checkpoints = positive_int(checkpoints, "checkpoints")
        self.tolerance = positive(tolerance, "checkpoint tolerance")

    def checkpoint_indices(self, n_demo: int) -> np.ndarray:
        idx = np.round(np.arange(1, self.checkpoints + 1) * (n_demo - 1) / self.checkpoints)
        return np.unique(idx.astype(int))

    def align(self, demo: np.ndarray, prompt: np.ndarray) -> Alignment:
        hd = start_heading(demo, self.heading_samples)
        hp = start_heading(prompt, self.heading_samples)
        rd, thd = polar_features(demo, demo[0], hd)
        rp, thp = polar_features(prompt, prompt[0], hp)
        k = len(prompt)
        ratios, used = [], []
        for ci in self.checkpoint_indices(len(demo)):
            if ci > k - 1 or rd[ci] < 0.05 * rd.max():
                continue
            lo = max(1, int(np.floor(ci * (1 - self.tolerance))))
            hi = min(k - 1, int(np.ceil(ci * (1 + self.tolerance))))
            j = lo + int(np.argmin(np.abs(wrap_angle(thp[lo:hi + 1] - thd[ci]))))
            ratios.append(rp[j] / rd[ci])
            used.append((int(ci), j))
        if ratios:
            lam = float(np.mean(ratios))
            fallback = False
        else:
            j = min(k, len(demo)) - 1
            if rd[j] <= 0 or rp[j] <= 0:
                raise ValueError("prompt too short to estimate the scale: it has not left its start")
            lam = float(rp[j] / rd[j])
            fallback = True
        angle = hp - hd
        t = prompt[0] - lam * rotation(angle) @ demo[0]
        T = Similarity(lam, angle, t)
        n = min(k, len(demo))
        misfit = np.linalg.norm(prompt[:n] - T.apply(demo[:n]), axis=1).mean()
        residual = float(misfit / max(path_length(prompt), 1e-300))
        return Alignment(T, residual, n, {
            "alignment": self.name, "checkpoints": used, "fallback": fallback,
            "heading_demo": hd, "heading_prompt": hp, "scale": lam})


class ProcrustesAlignment:
    """Similarity from the best-matching demonstration prefix (2-D Umeyama, no reflection).

    With ``pace_range`` ρ only prefixes of k/ρ … k·ρ samples are candidates for a k-sample
    prompt: a tempo prior for prompts sampled in time (20 Hz streams), which keeps a short,
    featureless prefix blown up many times from matching a long prompt.

    The prompt and every candidate demo prefix are resampled by arc length to the same
    ``points`` samples; for each prefix the least-squares similarity has a closed form (in
    complex numbers, ``a = Σ conj(u) z / Σ |u|²`` for centred demo points u and prompt points
    z); the prefix with the smallest relative residual wins. Vectorised over all prefixes.

    >>> demo = np.c_[np.linspace(0, 1, 60), np.sin(np.linspace(0, 4, 60))]
    >>> a = ProcrustesAlignment().align(demo, 3 * demo[:25] @ rotation(1.0).T)
    >>> a.matched_length, round(a.transform.scale, 6), round(a.transform.angle, 6)
    (25, 3.0, 1.0)
    """

    name = "procrustes"

    def __init__(self, points: int = 64, min_length: int = 3, stride: int = 4,
                 pace_range: float | None = None, pace_weight: float = 0.0,
                 segments: bool = False, start_weight: float = 0.0, start_penalty: float = 0.0):
        self.points = positive_int(points, "procrustes points", minimum=3)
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

    def _paced(self, lengths: np.ndarray, k: int) -> np.ndarray:
        """Prefix lengths within a factor ``pace_range`` of the prompt's k samples (a prompt
        sampled in time at the demo's rate and drawn at up to that many times its tempo);
        the nearest length if none is."""
        if self.pace_range is None:
            return lengths
        keep = lengths[(lengths >= k / self.pace_range) & (lengths <= k * self.pace_range)]
        if len(keep):
            return keep
        return lengths[[int(np.argmin(np.abs(np.log(lengths / k))))]]

    def _prompt(self, prompt):
        z = arc_length_resample(prompt, self.points)
        z = z[:, 0] + 1j * z[:, 1]
        zc = z - z.mean()
        if np.sum(np.abs(zc) ** 2) <= 0:
            raise ValueError("prompt does not move")
        return z, zc

    def _fit(self, xy, s, zc, ends):
        """Least-squares similarity onto the centred prompt ``zc`` of each prefix ending at arc
        positions ``ends`` (prefixes start at arc positions ``starts`` on the polyline ``xy``
        parametrised by ``s``). Returns relative residuals, complex factors a, prefix means
        and the residual vectors."""
        starts, stops = ends
        m = self.points
        u_arc = starts[:, None] + (stops - starts)[:, None] * np.linspace(0.0, 1.0, m)[None, :]
        u = (np.interp(u_arc.ravel(), s, xy[:, 0])
             + 1j * np.interp(u_arc.ravel(), s, xy[:, 1])).reshape(len(starts), m)
        u_mean = u.mean(axis=1, keepdims=True)
        uc = u - u_mean
        a = np.sum(np.conj(uc) * zc, axis=1) / np.sum(np.abs(uc) ** 2, axis=1)
        err = zc - a[:, None] * uc
        res = np.sum(np.abs(err) ** 2, axis=1) / np.sum(np.abs(zc) ** 2)
        return np.sqrt(np.maximum(res, 0.0)), a, u_mean[:, 0], err

    def _lengths(self, demo):
        s = arc_length(demo)
        lengths = np.arange(min(self.min_length, len(demo)), len(demo) + 1)
        return s, lengths[s[lengths - 1] > 0]

    def scores(self, demo: np.ndarray, prompt: np.ndarray):
        """Residual for every candidate prefix length; returns ``(lengths, residuals)``."""
        _, zc = self._prompt(prompt)
        s, lengths = self._lengths(demo)
        return lengths, self._fit(demo, s, zc, (np.zeros(len(lengths)), s[lengths - 1]))[0]

    def align(self, demo: np.ndarray, prompt: np.ndarray) -> Alignment:
        return self.align_many([demo], prompt)[0]

    def align_many(self, demos: list[np.ndarray], prompt: np.ndarray) -> list[Alignment]:
        """Align ``prompt`` to each of ``demos`` in one batch (a skill library's classify).

        All demos are laid end to end on one arc-length axis, so a single interpolation serves
        every candidate of every demo. A candidate is a demo segment (start, length): starts
        at 0 only, unless ``segments`` — then any start, with ``start_weight`` × (start ÷ demo
        length) + ``start_penalty`` (for any start > 0) added to the objective: a prior for
        prompts that begin where the demo did.
        Coarse-to-fine: every ``stride``-th length (and start), then every one around the three
        best coarse candidates of each demo (the residual varies smoothly with both)."""
        z, zc = self._prompt(prompt)
        k_prompt = len(prompt)
        parts, offset, xy, arcs = [], 0.0, [], []
        for d in demos:
            s, lengths = self._lengths(d)
            parts.append((offset, s, self._candidates(len(d), self._paced(lengths, k_prompt))))
            xy.append(d)
            arcs.append(s + offset)
            offset += s[-1] + 1.0
        xy, arcs = np.concatenate(xy), np.concatenate(arcs)

        def fit(cands):
            starts = np.concatenate([parts[i][0] + parts[i][1][c[:, 0]] for i, c in enumerate(cands)])
            stops = np.concatenate([parts[i][0] + parts[i][1][c.sum(1) - 1] for i, c in enumerate(cands)])
            res, a, u_mean, err = self._fit(xy, arcs, zc, (starts, stops))
            c = np.concatenate(cands)
            if self.pace_weight:  # tempo prior: penalise segments far from the prompt's pace
                res = res + self.pace_weight * np.log(c[:, 1] / k_prompt) ** 2
            if self.start_weight:
                n = np.concatenate([np.full(len(ci), len(parts[i][1])) for i, ci in enumerate(cands)])
                res = res + self.start_weight * c[:, 0] / n
            if self.start_penalty:  # a start of its own is one more degree of freedom
                res = res + self.start_penalty * (c[:, 0] > 0)
            return res, a, u_mean, err

        cands = [c for _, _, c in parts]
        if self.stride > 1:
            coarse = [self._coarse(c) for c in cands]
            cands = self._refined(coarse, fit(coarse)[0], cands)
        res, a, u_mean, err = fit(cands)
        out, k, length = [], 0, path_length(prompt)
        for c in cands:
            i = k + int(np.argmin(res[k:k + len(c)]))
            start, L = (int(v) for v in c[i - k])
            k += len(c)
            shift = z.mean() - a[i] * u_mean[i]
            T = Similarity(float(np.abs(a[i])), float(np.angle(a[i])),
                           np.array([shift.real, shift.imag]))
            residual = float(np.abs(err[i]).mean() / length)
            prior = (self.pace_weight * float(np.log(L / k_prompt)) ** 2
                     + self.start_weight * start / len(parts[len(out)][1])
                     + self.start_penalty * (start > 0))
            out.append(Alignment(T, residual, L, {
                "objective": float(res[i]),
                "score": residual + prior,
                "alignment": self.name, "matched_length": L, "matched_start": start,
                "scale": T.scale, "heading_demo": 0.0, "heading_prompt": T.angle}, start))
        return out

    def _candidates(self, n: int, lengths: np.ndarray) -> np.ndarray:
        """(C, 2) candidate (start, length) pairs on a demo of ``n`` samples."""
        if not self.segments:
            return np.stack([np.zeros(len(lengths), int), lengths], axis=1)
        starts = np.arange(n)
        grid = np.stack(np.meshgrid(starts, lengths, indexing="ij"), axis=-1).reshape(-1, 2)
        return grid[grid.sum(axis=1) <= n]

    def _refined(self, coarse: list, res: np.ndarray, full: list) -> list:
        """Per demo, the candidates of ``full`` within ``stride`` of its three best
        ``coarse`` ones (and of its best prefix, when segments are searched); ``res``: the
        coarse objectives, all demos end to end."""
        refined, k = [], 0
        for c, f in zip(coarse, full):
            r, k = res[k:k + len(c)], k + len(c)
            if len(c) == len(f):
                refined.append(f)
                continue
            best = c[np.argsort(r)[:3]]
            prefix = c[:, 0] == 0
            if self.segments and prefix.any():  # and the best prefix, always
                best = np.vstack([best, c[prefix][np.argmin(r[prefix])]])
            near = np.abs(f[:, None, :] - best[None, :, :]).max(axis=2).min(axis=1)
            refined.append(f[near <= self.stride])
        return refined

    def _coarse(self, cands: np.ndarray) -> np.ndarray:
        """Every ``stride``-th length (and start) of ``cands``, when there are enough."""
        lengths = np.unique(cands[:, 1])
        if len(lengths) <= 8 * self.stride:
            keep_len = np.ones(len(cands), bool)
        else:
            keep_len = np.isin(cands[:, 1], lengths[::self.stride])
        keep_start = cands[:, 0] % self.stride == 0
        coarse = cands[keep_len & keep_start]
        return coarse if len(coarse) else cands


ALIGNMENTS = {"paper": PaperAlignment, "procrustes": ProcrustesAlignment}


def make_alignment(spec) -> PaperAlignment | ProcrustesAlignment:
    """Build an alignment strategy from ``"paper"``, ``"procrustes"`` or ``{"name": ..., **params}``."""
    if isinstance(spec, (PaperAlignment, ProcrustesAlignment)):
        return spec
    if isinstance(spec, str):
        spec = {"name": spec}
    if not isinstance(spec, dict) or "name" not in spec:
        raise ValueError(f"alignment must be 'paper', 'procrustes' or a dict with 'name', got {spec!r}")
    params = {k: v for k, v in spec.items() if k != "name"}
    if spec["name"] not in ALIGNMENTS:
        raise ValueError(f"unknown alignment {spec['name']!r}; known: {sorted(ALIGNMENTS)}")
    try:
        return ALIGNMENTS[spec["name"]](**params)
    except TypeError as exc:
        raise ValueError(f"bad parameters for alignment {spec['name']!r}: {exc}") from None


__all__ = ["Similarity", "rotation", "path_length", "arc_length", "arc_length_resample",
           "start_heading", "polar_features", "wrap_angle", "Alignment", "PaperAlignment",
           "ProcrustesAlignment", "make_alignment", "as_trajectory"]
