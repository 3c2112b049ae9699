"""The paper's simulation study (§IV-A), as library functions.

A demonstration is moved three ways -- translation, scaling, rotation -- and the first part
of each moved copy is the prompt (the paper: "selecting an initial segment of the original
data as motion prompts"); the rest is the truth. Each method is fitted on the original
demonstration and completes the three prompts. The error is the paper's
``E = sum_i ||p(t_i) - p_hat(t_i)||`` over the common length, also reported as its running sum
``E(t)``, with the shape and endpoint errors of :mod:`p2a.bench.runner`.

Scaling and rotation act about the demonstration's centroid: ``p -> c + s R (p - c) + t``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from p2a.bench.cases import Case
from p2a.bench.method import Method
from p2a.bench.runner import predict_case, score
from p2a.geometry.similarity import Similarity


@dataclass
class SimResult:
    transform: str
    method: str
    label: str
    case: Case
    positions: np.ndarray
    stop_reason: str
    time_s: float
    metrics: dict

    @property
    def step_errors(self) -> np.ndarray:
        n = min(len(self.case.truth), len(self.positions))
        return np.linalg.norm(self.case.truth[:n] - self.positions[:n], axis=1)


def moved_case(demo: np.ndarray, name: str, transform: str, scale: float = 1.0,
               angle_deg: float = 0.0, translation=(0.0, 0.0), fraction: float = 0.5,
               cut: str = "arclength", noise: float = 0.0, seed: int = 0,
               min_prompt: int = 12) -> Case:
    """The demo moved about its centroid, cut at ``fraction`` (of arc length or of samples)."""
    from p2a.bench.cases import cut_index

    demo = np.asarray(demo, dtype=float)
    c = demo.mean(axis=0)
    angle = np.deg2rad(float(angle_deg))
    T = Similarity.about(c, float(scale), angle, c + np.asarray(translation, float))
    target = T.apply(demo)
    if cut == "arclength":
        k = cut_index(target, fraction, min_prompt)
    elif cut == "samples":
        k = max(int(round(fraction * len(target))), int(min_prompt))
    else:
        raise ValueError(f"cut must be 'arclength' or 'samples', got {cut!r}")
    prompt = target[:k].copy()
    if noise > 0:
        prompt += noise * np.random.default_rng(seed).standard_normal(prompt.shape)
    t_eff = T.translation          # the similarity as p -> s R p + t', for the record
    return Case(case_id=f"{name}/{transform}", shape=name, half="sim", reference=0, demo=0,
                fraction=float(fraction), jitter=float(noise), scale=float(scale),
                angle=float(angle), translation=(float(t_eff[0]), float(t_eff[1])),
                prompt=prompt, truth=target[k:].copy(), target=target, reference_demo=demo,
                similarity=T)


def run_simulation(demo: np.ndarray, methods: dict[str, Method], cases: dict[str, Case]
                   ) -> list[SimResult]:
    """Fit each method once on ``demo`` and complete every case."""
    results = []
    for key, method in methods.items():
        model = method.make().fit(demo)
        for tname, case in cases.items():
            t0 = time.perf_counter()
            pred = predict_case(method, model, case)
            dt = time.perf_counter() - t0
            pos = np.asarray(pred.positions, float).reshape(-1, 2)
            results.append(SimResult(tname, key, method.display, case, pos,
                                     getattr(pred, "stop_reason", ""), dt,
                                     score(case.truth, pos)))
    return results


def error_rows(results: list[SimResult], dt: float) -> list[dict]:
    """One row per (transform, method, predicted step): positions, step error, running E."""
    rows = []
    for r in results:
        k = r.case.k
        e = r.step_errors
        E = np.cumsum(e)
        for i, p in enumerate(r.positions):
            has = i < len(e)
            truth = r.case.truth[i] if i < len(r.case.truth) else (np.nan, np.nan)
            rows.append({"transform": r.transform, "method": r.method, "step": i + 1,
                         "t": (k + i) * dt, "x_true": float(truth[0]), "y_true": float(truth[1]),
                         "x_pred": float(p[0]), "y_pred": float(p[1]),
                         "error": float(e[i]) if has else float("nan"),
                         "E": float(E[i]) if has else float("nan")})
    return rows


def summary(results: list[SimResult]) -> dict:
    """{transform: {method: metrics + steps, stop_reason, time_s, prompt/truth lengths}}."""
    out: dict = {}
    for r in results:
        out.setdefault(r.transform, {})[r.method] = {
            **r.metrics, "label": r.label, "stop_reason": r.stop_reason, "time_s": r.time_s,
            "prompt_samples": r.case.k, "truth_samples": len(r.case.truth),
            "scale": r.case.scale, "angle_deg": float(np.rad2deg(r.case.angle))}
    return out


def plot_trajectories(results: list[SimResult], demo: np.ndarray, path, title: str = "") -> None:
    """One panel per transform: demo, prompt, truth and every method's prediction."""
    import matplotlib.pyplot as plt

    transforms = list(dict.fromkeys(r.transform for r in results))
    methods = list(dict.fromkeys(r.method for r in results))
    fig, axes = plt.subplots(1, len(transforms), figsize=(4.6 * len(transforms), 4.4),
                             squeeze=False)
    for ax, tname in zip(axes[0], transforms):
        rs = [r for r in results if r.transform == tname]
        case = rs[0].case
        ax.plot(demo[:, 0], demo[:, 1], "-", color="0.75", lw=1.2, label="demonstration")
        ax.plot(case.truth[:, 0], case.truth[:, 1], "--", color="0.35", lw=1.2, label="truth")
        ax.plot(case.prompt[:, 0], case.prompt[:, 1], "k-", lw=2.4, label="prompt")
        for r in rs:
            i = methods.index(r.method)
            ax.plot(r.positions[:, 0], r.positions[:, 1], "-", color=f"C{i}", lw=1.6,
                    label=r.label)
        ax.plot(*case.prompt[-1], "ko", ms=4)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_title(tname.capitalize())
        ax.set_xlabel("x (m)")
        ax.grid(True, alpha=0.3)
    axes[0][0].set_ylabel("y (m)")
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8)
    if title:
        fig.suptitle(title)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    fig.savefig(path, dpi=130)
    plt.close(fig)


def plot_errors(results: list[SimResult], path, dt: float) -> None:
    """Rows = transforms; columns = X(t), Y(t), running E(t)."""
    import matplotlib.pyplot as plt

    transforms = list(dict.fromkeys(r.transform for r in results))
    methods = list(dict.fromkeys(r.method for r in results))
    fig, axes = plt.subplots(len(transforms), 3, figsize=(13, 3.0 * len(transforms)),
                             squeeze=False)
    for row, tname in zip(axes, transforms):
        rs = [r for r in results if r.transform == tname]
        case = rs[0].case
        t_all = np.arange(len(case.target)) * dt
        t_pred0 = case.k * dt
        for d, ax in enumerate(row[:2]):
            ax.plot(t_all, case.target[:, d], "--", color="0.35", lw=1.2,
                    label="truth (moved demo)")
            ax.plot(t_all[:case.k], case.prompt[:, d], "k-", lw=2.2, label="prompt")
            for r in rs:
                i = methods.index(r.method)
                ax.plot(t_pred0 + np.arange(len(r.positions)) * dt, r.positions[:, d], "-",
                        color=f"C{i}", lw=1.5, label=r.label)
            ax.set_ylabel(f"{'XY'[d]} (m)")
            ax.axvline(t_pred0, color="0.6", lw=0.8, ls=":")
            ax.grid(True, alpha=0.3)
        ax = row[2]
        for r in rs:
            i = methods.index(r.method)
            E = np.cumsum(r.step_errors)
            ax.plot(t_pred0 + np.arange(len(E)) * dt, E, "-", color=f"C{i}", lw=1.5,
                    label=f"{r.label}: E = {E[-1]:.3g} m" if len(E) else r.label)
        ax.set_ylabel("E (m), running sum")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
        row[0].set_title(f"{tname.capitalize()}: X(t)", fontsize=9)
        row[1].set_title(f"{tname.capitalize()}: Y(t)", fontsize=9)
        row[2].set_title(f"{tname.capitalize()}: E = Σ‖p − p̂‖", fontsize=9)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(path, dpi=120)
    plt.close(fig)
