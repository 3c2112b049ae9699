"""What the multi-demonstration peers share: checked renditions and the replay peer's alignment settings.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from p2a.model.presets import PRESETS
from p2a.prediction import Prediction
from p2a.validation import as_trajectory, require_moving

#: The replay peer's alignment settings: GeoGP's default tempo prior and coarse pass
#: (:data:`~p2a.model.presets.PRESETS` ``["default"]``), so the two differ only in what follows
#: the alignment.
REPLAY_SETTINGS = {key: PRESETS["default"]["alignment"][key]
                   for key in ("pace_range", "pace_weight", "tempo_range", "tempo_factor",
                               "coarse_points")}
def as_renditions(renditions, min_len: int = 3) -> list[np.ndarray]:
    """K renditions as a list of float (T_k, d) arrays of one d, or ``ValueError`` naming the
    rendition at fault. One (T, d) array (or a (K, T, d) array) is accepted too.

    >>> [r.shape for r in as_renditions(np.zeros((1, 5, 2)) + np.arange(5)[:, None])]
    [(5, 2)]
    >>> as_renditions([np.eye(3)[:, :2], np.eye(3)])
    Traceback (most recent call last):
    ...
    ValueError: rendition 1 must have shape (T, 2), got (3, 3)
    """
    if hasattr(renditions, "detach"):  # torch.Tensor
        renditions = renditions.detach().cpu().numpy()
    if isinstance(renditions, np.ndarray):
        if renditions.ndim == 2:
            renditions = [renditions]
        elif renditions.ndim == 3:
            renditions = list(renditions)
        else:
            raise ValueError(f"renditions must be a list of (T, d) arrays, a (T, d) array or a "
                             f"(K, T, d) array, got shape {renditions.shape}")
    else:
        renditions = list(renditions)
        if renditions and all(np.ndim(r) == 1 for r in renditions):  # one list of points
            renditions = [renditions]
    if not renditions:
        raise ValueError("no renditions given")
    out, dim = [], None
    for i, r in enumerate(renditions):
        r = as_trajectory(r, f"rendition {i}", min_len=min_len, dim=dim)
        require_moving(r, f"rendition {i}")
        dim = r.shape[1]
        out.append(r)
    return out
def with_info(pred: Prediction, **info) -> Prediction:
    return dataclasses.replace(pred, info={**pred.info, **info})
