"""How well a skill library's probabilities are calibrated: expected calibration error and a
reliability diagram of the top skill's probability against how often it is right.

    >>> round(ece([0.9, 0.9, 0.6, 0.6], [True, True, True, False], bins=5), 12)
    0.1
"""

from __future__ import annotations

import numpy as np

__all__ = ["ece", "reliability", "plot_reliability"]


def reliability(confidence, correct, bins: int = 10) -> list[dict]:
    """Per equal-width bin of ``confidence`` (the top skill's probability, (n,)): its share of
    the prompts, mean confidence and accuracy (``correct`` (n,) bool)."""
    conf = np.asarray(confidence, float)
    ok = np.asarray(correct, float)
    if conf.shape != ok.shape or conf.ndim != 1 or len(conf) == 0:
        raise ValueError("confidence and correct must be equal-length, non-empty 1-D arrays")
    edges = np.linspace(0.0, 1.0, bins + 1)
    out = []
    for a, b in zip(edges[:-1], edges[1:]):
        m = (conf > a) & (conf <= b) if a > 0 else (conf >= a) & (conf <= b)
        if m.any():
            out.append({"low": float(a), "high": float(b), "share": float(m.mean()),
                        "confidence": float(conf[m].mean()), "accuracy": float(ok[m].mean())})
    return out


def ece(confidence, correct, bins: int = 10) -> float:
    """Expected calibration error: Σ_bins share × |mean confidence − accuracy|."""
    return float(sum(b["share"] * abs(b["confidence"] - b["accuracy"])
                     for b in reliability(confidence, correct, bins)))


def plot_reliability(curves: dict, path) -> None:
    """A reliability diagram: one curve per name -> (confidence, correct)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4.6, 4.2), dpi=120)
    ax.plot([0, 1], [0, 1], color="0.6", lw=0.8, ls=":")
    for name, (conf, ok) in curves.items():
        r = reliability(conf, ok)
        ax.plot([b["confidence"] for b in r], [b["accuracy"] for b in r], "o-", ms=3,
                label=f"{name} (ECE {ece(conf, ok):.3f})")
    ax.set_xlabel("probability of the top skill")
    ax.set_ylabel("share of prompts where it is right")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
