"""The signature index's recall among many skills: is a prompt's own skill among its candidates?

A library of more than ``index["above"]`` skills aligns only the candidates its signature
index (:class:`p2a.skills.index.SignatureIndex`) hands it; a prompt whose own skill is not
among them cannot be classified correctly. :func:`index_recall_rows` builds the index alone
(no skill is fitted, nothing is aligned) over the same skills as
:func:`p2a.bench.few_shot.scale_rows` — the single-shape LASA sets of ``library_shapes``, each
of K renditions, and distractors up to ``skills`` — and ranks every prompt's skills as the
library would: with the tempo prior of the library's alignment (GeoGP's default by default).

    >>> rows = index_recall_rows(["Sshape"], ks=[1], skills=40, fractions=[0.5], max_prompts=2)
    >>> [(r["k"], r["recalled"]) for r in rows]
    [(1, True), (1, True)]
    >>> summarise_index_recall(rows)[0]["recall"]
    1.0
"""

from __future__ import annotations

import numpy as np

from p2a.bench.cases import make_cases
from p2a.datasets.lasa import load_shape
from p2a.skills.index import SignatureIndex, TempoPrior

__all__ = ["index_recall_rows", "summarise_index_recall"]


def _default_tempo() -> TempoPrior | None:
    from p2a.model.geogp import GeoGP

    return TempoPrior.of(GeoGP().alignment)


def index_recall_rows(shapes, ks=(1, 3), skills: int = 1000, fractions=(0.3, 0.5, 0.7, 0.9),
                      jitter=(0.0005,), seed: int = 0, library_shapes=None, rivals=None,
                      candidates: int = 32, index: dict | None = None, tempo="default",
                      max_prompts: int | None = None) -> list[dict]:
    """One row per prompt of :func:`p2a.bench.few_shot.scale_rows` (the same library, the same
    prompts): ``shape``, ``half``, ``k``, ``case``, ``fraction``, ``rank`` (the own skill's
    place in the index's order, 1 = first) and ``recalled`` (rank ≤ ``candidates``).
    ``index``: ``SkillLibrary``'s ``index`` settings (``points``, ``prefixes``; the library's
    defaults otherwise); ``tempo``: the :class:`~p2a.skills.index.TempoPrior` to rank with
    (``"default"``: GeoGP's default alignment's; None: fit alone)."""
    from p2a.bench.distractors import distractors
    from p2a.skills.library import _index_settings

    settings = _index_settings(index)
    tempo = _default_tempo() if tempo == "default" else tempo
    library_shapes = list(shapes if library_shapes is None else library_shapes)
    if rivals is None:
        rivals = distractors(int(skills) - len(library_shapes), seed=seed)
    every = make_cases(list(shapes), fractions, jitter, seed=seed)
    rows = []
    for k in ks:
        idx = SignatureIndex(settings["points"], settings["prefixes"])
        for name in library_shapes:
            demos = load_shape(name)
            idx.add(name, list(demos[:k]) if k > 1 else demos[0])
        for name, demo in rivals:
            idx.add(name, demo)
        for name in shapes:
            for c in [c for c in every if c.shape == name and c.demo >= k][:max_prompts]:
                m = idx.match(c.prompt, tempo)
                rank = 1 + int(np.sum(m > m[idx.names.index(name)]))
                rows.append({"shape": name, "half": c.half, "k": k, "case": c.case_id,
                             "fraction": c.fraction, "rank": rank,
                             "recalled": rank <= int(candidates), "skills": len(idx)})
    return rows


def summarise_index_recall(rows: list[dict]) -> list[dict]:
    """Per K and fraction, then per K over every fraction (``fraction`` None): ``prompts``,
    ``recalled`` (count), ``recall`` (share) and the worst ``rank``."""
    out = []
    for k in sorted({r["k"] for r in rows}):
        mine = [r for r in rows if r["k"] == k]
        for f in sorted({r["fraction"] for r in mine}) + [None]:
            part = [r for r in mine if f is None or r["fraction"] == f]
            hits = sum(bool(r["recalled"]) for r in part)
            out.append({"k": k, "fraction": f, "prompts": len(part), "recalled": hits,
                        "recall": hits / len(part), "worst_rank": max(r["rank"] for r in part)})
    return out
