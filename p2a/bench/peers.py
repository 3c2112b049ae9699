"""Multi-demonstration peers: what a few-shot model is compared with.

A skill is given as K *renditions* -- K demonstrations of one skill, each a (T_k, d) array
(d = 2 or 3, the same d for all; any lengths, placements, scales and rotations).
``fit(renditions)`` takes a list of them, or one array (K = 1).

* :class:`MultiReferenceReplay` -- aligns the prompt with every rendition (the alignment of
  the replay peer, conf/model/procrustes_replay.yaml), picks the rendition with the lowest
  alignment score and replays it from the matched point: one
  :class:`~p2a.predictors.replay.ProcrustesReplay` per rendition. With K = 1 it *is* the replay peer.
* :class:`ProMPPeer` -- a probabilistic movement primitive (movement_primitives' ``ProMP``)
  over the renditions mapped into rendition 0's frame and parametrised by arc-length phase,
  conditioned on the prompt.

:func:`peer_rows` measures both on LASA's single-shape sets (renditions from demos 0..K-1,
prompts from the other demonstrations of the shape, moved by the benchmark's random similarities);
:func:`peer_table` summarises the rows (median / p90 shape error).
"""

from __future__ import annotations

import numpy as np

from p2a.predictors.multi_reference_replay import MultiReferenceReplay
from p2a.predictors.promp import ProMPPeer

PEERS = {"multi_replay": MultiReferenceReplay, "promp": ProMPPeer}
"""The peers :func:`peer_rows` measures, by name."""
def single_shapes() -> dict[str, list[str]]:
    """LASA's 26 single-shape sets (no ``Multi_Models_*``), by the benchmark's dev/test halves
    (:func:`p2a.datasets.lasa.split_halves`, 13 each)."""
    from p2a.datasets import lasa

    return {half: [n for n in names if not n.startswith(lasa.MIXED_PREFIX)]
            for half, names in lasa.split_halves().items()}
def peer_rows(shapes=("dev", "test"), ks=(1, 2, 3), fractions=(0.3, 0.5),
              prompts=(3, 4, 5, 6), seed: int = 0, peers=None) -> list[dict]:
    """One row per (peer, K, case): the peers fitted on demos 0..K-1 of each shape, asked to
    complete prompts from demos ``prompts`` moved by the benchmark's random similarity (scale
    0.5-2, rotation, shift; :func:`p2a.bench.cases.make_cases` with reference 0, clean) and
    cut at each of ``fractions`` of their arc length (:func:`p2a.bench.cases.cut_index`).

    ``shapes``: halves or names (:func:`p2a.datasets.lasa.resolve_shapes`), ``Multi_Models_*``
    dropped. ``peers``: name -> factory (default :data:`PEERS`). Row keys: peer, K, shape,
    half, demo, fraction, case_id, shape_error, steps, error (empty, or what the case raised;
    its shape error is then NaN).
    """
    import time

    from p2a.bench.cases import make_cases
    from p2a.bench.runner import score
    from p2a.datasets import lasa

    peers = PEERS if peers is None else peers
    names = [n for n in lasa.resolve_shapes(shapes if isinstance(shapes, str) else list(shapes))
             if not n.startswith(lasa.MIXED_PREFIX)]
    rows = []
    for name in names:
        demos = lasa.load_shape(name)
        cases = [c for c in make_cases([name], fractions=fractions, jitter=(0.0,), seed=seed,
                                       references=(0,)) if c.demo in set(prompts)]
        for peer, make in peers.items():
            for K in ks:
                model = make().fit(demos[:K])
                for c in cases:
                    row = {"peer": peer, "K": int(K), "shape": name, "half": c.half,
                           "demo": c.demo, "fraction": c.fraction, "case_id": c.case_id,
                           "shape_error": float("nan"), "steps": 0, "error": ""}
                    t0 = time.perf_counter()
                    try:
                        pred = model.predict(c.prompt)
                        got = score(c.truth, pred.positions, last=c.prompt[-1])
                        row.update(shape_error=got["shape_error"], steps=got["steps"])
                    except ValueError as exc:
                        row["error"] = f"{type(exc).__name__}: {exc}"
                    row["time_s"] = time.perf_counter() - t0
                    rows.append(row)
    return rows
def peer_table(rows: list[dict]) -> list[dict]:
    """Median and p90 shape error (finite values) per (peer, K, half, fraction), sorted.

    >>> peer_table([{"peer": "promp", "K": 1, "half": "dev", "fraction": 0.5,
    ...              "shape_error": e} for e in (0.1, 0.2, 0.3)])
    [{'peer': 'promp', 'K': 1, 'half': 'dev', 'fraction': 0.5, 'n': 3, 'median': 0.2, 'p90': 0.28}]
    """
    groups: dict[tuple, list[float]] = {}
    for r in rows:
        groups.setdefault((r["peer"], r["K"], r["half"], r["fraction"]), []).append(
            r["shape_error"])
    out = []
    for (peer, K, half, f), errs in sorted(groups.items()):
        a = np.asarray(errs, dtype=float)
        a = a[np.isfinite(a)]
        out.append({"peer": peer, "K": K, "half": half, "fraction": f, "n": int(len(a)),
                    "median": round(float(np.median(a)), 6) if len(a) else float("nan"),
                    "p90": round(float(np.percentile(a, 90)), 6) if len(a) else float("nan")})
    return out
