"""Benchmark cases: the cross-demo protocol on LASA.

Per shape, one demonstration is the *reference* (what the model is fitted on). Every other
demonstration of the same shape (:func:`p2a.datasets.lasa.same_motion`) becomes a
*target*: it is moved by a random similarity ``p -> s R p + t`` with R a rotation by
``a ~ U[-pi, pi)`` (in 3-D, a Haar-uniform rotation of space), ``log s ~ U[log s_min,
log s_max]`` (default 0.5-2) and ``t ~ U[-T, T]^d`` (default T = 0.2 m). With ``surface``
every demonstration of a shape is first drawn onto one curved surface
(:func:`p2a.datasets.lasa.load_shape`): the 3-D benchmark. The target is cut at each prompt
fraction of its *arc length*: the prompt is the first samples up to that point (at least
``min_prompt`` of them), the truth is the rest.
Each prompt is used clean and with jitter: i.i.d. Gaussian noise of ``std`` metres added to
the prompt samples (never to the truth).

Randomness is a pure function of ``(seed, shape, reference, target demo)``, so a case is the
same whatever subset or shard of shapes is run, and the fractions and jitter levels of one
target share one similarity and one noise draw.

Example::

    >>> from p2a.bench.cases import make_cases
    >>> cases = make_cases(["Angle"], fractions=[0.3], jitter=[0.0])
    >>> len(cases), cases[0].prompt.shape[1]
    (6, 2)
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field

import numpy as np

from p2a.datasets import lasa
from p2a.geometry.similarity import Similarity


@dataclass(frozen=True)
class Case:
    """One prompt to complete.

    ``prompt`` (k, d) and ``truth`` (H, d) are in the prompt frame; ``truth`` starts at the
    sample after the prompt's last one. ``target`` is the whole clean moved demonstration,
    ``reference_demo`` the (unmoved) demonstration the model is fitted on; ``similarity`` the
    similarity that moved it, ``angle`` its rotation angle (in 3-D: about its axis).
    """

    case_id: str
    shape: str
    half: str
    reference: int
    demo: int
    fraction: float
    jitter: float
    scale: float
    angle: float
    translation: tuple[float, ...]
    prompt: np.ndarray = field(repr=False)
    truth: np.ndarray = field(repr=False)
    target: np.ndarray = field(repr=False)
    reference_demo: np.ndarray = field(repr=False, default=None)
    surface: str | None = None
    similarity: Similarity | None = field(repr=False, default=None)

    @property
    def k(self) -> int:
        return len(self.prompt)

    @property
    def goal(self) -> np.ndarray:
        """The true end point of the moved target (what the oracle DMP is given)."""
        return self.target[-1]

    def meta(self) -> dict:
        """Flat, CSV-friendly description (no arrays)."""
        return {
            "case_id": self.case_id, "shape": self.shape, "half": self.half,
            "reference": self.reference, "demo": self.demo, "fraction": self.fraction,
            "jitter": self.jitter, "scale": self.scale, "angle": self.angle,
            **{f"t{ax}": v for ax, v in zip("xyz", self.translation)},
            "surface": self.surface or "", "k": self.k, "horizon": len(self.truth),
        }


def random_similarity(rng: np.random.Generator, dim: int, scale_range=(0.5, 2.0),
                      translation_range: float = 0.2, rotate: bool = True) -> Similarity:
    """A random similarity of d-space: a rotation by U[-π, π) (planar) or Haar-uniform in
    SO(3), a log-uniform scale in ``scale_range``, a shift uniform in [−T, T]^d."""
    s_lo, s_hi = (float(v) for v in scale_range)
    if dim == 2:
        turn = float(rng.uniform(-np.pi, np.pi)) if rotate else 0.0
    else:
        from scipy.spatial.transform import Rotation

        turn = Rotation.random(random_state=rng).as_matrix() if rotate else np.eye(dim)
    scale = float(np.exp(rng.uniform(np.log(s_lo), np.log(s_hi))))
    return Similarity(scale, turn, rng.uniform(-translation_range, translation_range, size=dim))


def rotation_angle(T: Similarity) -> float:
    """The angle (rad) T turns by: signed in the plane, about its axis in space."""
    if T.dim == 2:
        return float(T.angle)
    return float(np.arccos(np.clip((np.trace(T.rotation) - 1) / 2, -1.0, 1.0)))


def cut_index(points: np.ndarray, fraction: float, min_prompt: int) -> int:
    """Number of prompt samples: up to the first sample at ``fraction`` of the arc length."""
    if not 0.0 < fraction < 1.0:
        raise ValueError(f"prompt fraction must be in (0, 1), got {fraction}")
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    k = int(np.searchsorted(s, fraction * s[-1])) + 1
    k = max(k, int(min_prompt))
    if k >= len(points) - 1:
        raise ValueError(f"prompt of {k} samples leaves nothing to predict")
    return k


def _rng(seed: int, *parts) -> np.random.Generator:
    key = [int(seed)] + [zlib.crc32(str(p).encode()) for p in parts]
    return np.random.default_rng(key)


def make_cases(shapes, fractions=(0.2, 0.3, 0.5), jitter=(0.0, 0.0005), seed: int = 0,
               references=(0,), scale_range=(0.5, 2.0), translation_range: float = 0.2,
               rotate: bool = True, min_prompt: int = 12, n_samples: int = 200,
               unit_scale: float = 0.004, resample: str = "time",
               max_targets: int | None = None, surface: str | None = None) -> list[Case]:
    """All cases for ``shapes`` (names; see :func:`p2a.datasets.lasa.resolve_shapes`).

    ``max_targets`` keeps only the first that many target demos per (shape, reference),
    for quick runs. ``surface``: None (planar LASA), a surface name or ``"mixed"`` (3-D).
    """
    s_lo, s_hi = (float(v) for v in scale_range)
    if not 0 < s_lo <= s_hi:
        raise ValueError(f"scale_range must be 0 < lo <= hi, got {scale_range}")
    cases: list[Case] = []
    for name in lasa.resolve_shapes(shapes if isinstance(shapes, str) else list(shapes)):
        demos = lasa.load_shape(name, n_samples=n_samples, unit_scale=unit_scale,
                                resample=resample, surface=surface)
        where = lasa.surface_of(name, surface)
        half = lasa.half_of(name)
        for ref in references:
            ref = int(ref)
            if not 0 <= ref < len(demos):
                raise ValueError(f"reference demo {ref} out of range for {name}")
            targets = lasa.same_motion(name, demos, ref)
            if max_targets is not None:
                targets = targets[: int(max_targets)]
            for j in targets:
                rng = _rng(seed, name, ref, j)
                T = random_similarity(rng, demos[j].shape[1], (s_lo, s_hi), translation_range,
                                      rotate)
                unit_noise = rng.standard_normal(demos[j].shape)
                target = T.apply(demos[j])
                for f in fractions:
                    k = cut_index(target, float(f), min_prompt)
                    for sigma in jitter:
                        prompt = target[:k] + float(sigma) * unit_noise[:k]
                        cid = f"{name}/r{ref}/d{j}/f{float(f):g}/j{float(sigma):g}"
                        cases.append(Case(
                            case_id=cid, shape=name, half=half, reference=ref, demo=j,
                            fraction=float(f), jitter=float(sigma), scale=T.scale,
                            angle=rotation_angle(T),
                            translation=tuple(float(v) for v in T.translation), prompt=prompt,
                            truth=target[k:].copy(), target=target,
                            reference_demo=demos[ref], surface=where, similarity=T))
    return cases


def with_models(cases, make_model):
    """Each case with a model fitted on its reference demo, ``make_model().fit(demo)``, once
    per shape (every case of a shape shares its model): yields ``(case, model)``."""
    fitted = {}
    for case in cases:
        if case.shape not in fitted:
            fitted[case.shape] = make_model().fit(case.reference_demo)
        yield case, fitted[case.shape]


def skill_library_demos(reference: int = 0, n_samples: int = 200, unit_scale: float = 0.004,
                        resample: str = "time", surface: str | None = None) -> dict[str, np.ndarray]:
    """One prepared demonstration per LASA shape (all 30), for the skill library (on the
    shapes' surfaces with ``surface``)."""
    return {name: lasa.load_shape(name, n_samples, unit_scale, resample, surface)[reference]
            for name in lasa.shape_names()}
