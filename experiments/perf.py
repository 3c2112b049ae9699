"""Speed and memory of p2a's prediction path, measured (issue 6).

    python -m experiments.perf                     # writes perf.json into the Hydra run dir
    python -m experiments.perf latency.skills=10 fit.lengths=[200]

(a) one rollout step: a naive GPyTorch posterior call vs the cached fast path, same model;
(b) takeover latency: ``classify`` + ``complete`` on a library of 200-sample demos with a
    100-sample prompt, against a naive rollout (GPyTorch call per step) of the same length;
(c) fit time for 200- and 1000-sample demos, as configured (hyperparameters by MAP) and fixed;
(d) the controller: one 1 kHz step (controller + physics) vs a bare physics step, holding a pose
    and drawing a circle;
(e) memory per skill in a library (traced heap growth and the arrays a skill holds).
(f) long demonstrations: fit + predict time, peak memory and exact-prefix accuracy against
the demo's length, one exact GP vs local experts (:mod:`p2a.gp.experts`), with a plot.
(g) library size: classify + complete time, top-1 and adding a skill, for libraries of the 26
single-shape LASA skills among distractor skills (:mod:`p2a.bench.distractors`), half
prompts from the other demonstrations, with a plot; and the rendition ceiling: the top-1 that the best of
each shape's other renditions would reach among the same distractors.
(h) few-shot skills of K renditions: fitting K LASA demos of one shape (K demonstrations of it) against
one of them; ``SkillLibrary.learn`` of one more rendition into (b)'s library, each of its skills
in turn, round by round until every skill has K (medians over the skills of each round); and
classify + complete on that library with (b)'s prompt, at K = 1 before the learning and at K.
All numbers are medians over ``repeats``; ratios come from the same run.
"""

from __future__ import annotations

import json
import logging
import os
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import hydra
import numpy as np
from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig, OmegaConf

from p2a import GeoGP, Similarity, SkillLibrary
from p2a.config import checked
from p2a.datasets.demos import demo_names, load_demo
from p2a.geometry.paths import arc_length_resample


@dataclass
class Step:
    """(a) one rollout step, naive GPyTorch call vs the fast path."""

    demo_length: int = 200
    calls: int = 200


@dataclass
class Latency:
    """(b) classify + complete on a library."""

    skills: int = 30
    demo_length: int = 200
    prompt_length: int = 100


@dataclass
class Fit:
    """(c) fit time."""

    lengths: list[int] = field(default_factory=lambda: [200, 1000])


@dataclass
class Controller:
    """(d) one 1 kHz control step vs a bare physics step: ``steps`` per block, control and
    bare physics blocks alternating, ``blocks`` of each (medians over them)."""

    enabled: bool = True
    steps: int = 500
    blocks: int = 15


@dataclass
class Long:
    """(f) long demos: one exact GP up to ``exact_up_to``, local experts for all; ``experts``:
    {size, overlap}, None: what GeoGP() uses above 1500 training windows."""

    enabled: bool = True
    lengths: list[int] = field(default_factory=lambda: [1000, 2000, 5000, 10000, 20000])
    exact_up_to: int = 4000
    experts: Any = None


@dataclass
class Library:
    """(g) 26 LASA skills among distractors, grown through these ``sizes``;
    ``prompts_per_shape``: half prompts (other demonstrations) per LASA shape; ``ceiling``: also the
    best any shape's demo could do among the distractors."""

    enabled: bool = True
    sizes: list[int] = field(default_factory=lambda: [30, 100, 300, 1000])
    prompts_per_shape: int = 2
    ceiling: bool = True


@dataclass
class FewShot:
    """(h) skills of several renditions: fit, learn, classify + complete. ``renditions``: K
    (the library is also timed at K = 1 for the ratio); ``shape``: fit on the first K LASA
    demonstrations of this shape; ``skills``: (b)'s library, each skill learning
    K - 1 more renditions."""

    enabled: bool = True
    renditions: int = 3
    shape: str = "Angle"
    demo_length: int = "${latency.demo_length}"
    skills: int = "${latency.skills}"
    prompt_length: int = "${latency.prompt_length}"

    def __post_init__(self):
        if self.renditions < 2:
            raise ValueError(f"few_shot.renditions must be at least 2, got {self.renditions}")


@dataclass
class PerfApp:
    """experiments.perf's settings: medians over ``repeats``; ``model``: the GeoGP settings
    used throughout (GeoGP(): the best preset)."""

    seed: int = 0
    repeats: int = 7
    step: Step = field(default_factory=Step)
    latency: Latency = field(default_factory=Latency)
    fit: Fit = field(default_factory=Fit)
    controller: Controller = field(default_factory=Controller)
    long: Long = field(default_factory=Long)
    library: Library = field(default_factory=Library)
    few_shot: FewShot = field(default_factory=FewShot)
    model: Any = field(default_factory=lambda: {"preset": "default"})
    output: str = "perf.json"


ConfigStore.instance().store(name="perf_schema", node=PerfApp)

log = logging.getLogger(__name__)

# _OPEN: the libraries timed here have no open-set rule (open_set=None), so that every prompt
# is completed and every timing is of classify + complete; the rule only gates a commit and
# leaves scores and predictions as they are. Commits under the default rule, at 30 and 1000
# skills: experiments.open_set and experiments.few_shot.


def median_time(fn, repeats: int, inner: int = 1) -> float:
    """Median wall time of ``fn()`` in seconds (per inner call), after one warm-up."""
    fn()
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        for _ in range(inner):
            fn()
        times.append((time.perf_counter() - t) / inner)
    return float(np.median(times))


def demo_of_length(i: int, n: int, rng) -> np.ndarray:
    """Bundled demo i (cycled), arc-length resampled to n samples, slightly moved."""
    names = demo_names()
    base = arc_length_resample(load_demo(names[i % len(names)]), n)
    T = Similarity(rng.uniform(0.8, 1.2), rng.uniform(-0.5, 0.5), rng.normal(scale=0.01, size=2))
    return T.apply(base) + rng.normal(scale=1e-4, size=base.shape)


class NaiveStep:
    """The fast path's interface, answered by one GPyTorch posterior call (mean and variance,
    as a plain rollout would make) per step."""

    def __init__(self, gp, fast):
        self.gp, self.fast = gp, fast

    def predict_one(self, x):
        mean, var = self.gp.predict_gpytorch(x[None, :])
        # back to the GP's standardised units, which the rollout expects
        return (mean[0] - self.gp.y_mean) / self.gp.y_scale, var[0] / self.gp.y_scale ** 2

    def mean_one_nearest(self, x):
        mean, _ = self.predict_one(x)
        return mean, self.fast.mean_one_nearest(x)[1]   # the stopping rule's phase: cheap

    def mean_doubt_nearest(self, x):
        """The extrapolation guard's view: the mean from the posterior call, the doubt and the
        phase from the fast path (both cheap)."""
        mean, _ = self.predict_one(x)
        _, doubt, nearest = self.fast.mean_doubt_nearest(x)
        return mean, doubt, nearest


def love_step(gp, x):
    """GPyTorch's own fast path: one posterior call with ``fast_pred_var`` (LOVE variances)."""
    import gpytorch
    import torch
    m = gp.Yn.shape[1]
    with torch.no_grad(), gpytorch.settings.fast_pred_var():
        post = gp.model(torch.as_tensor(x[None, :]).expand(m, 1, len(x)))
        return post.mean.numpy(), post.variance.numpy()


def naive_predict(model: GeoGP, prompt, max_steps: int):
    fast = model.gp.predictor
    model.gp.predictor = _Swap(fast, NaiveStep(model.gp, fast))
    try:
        return model.predict(prompt, max_steps=max_steps, stop=False)
    finally:
        model.gp.predictor = fast


class _Swap:
    """Keeps the fast predictor's attributes but answers the per-step calls the naive way."""

    def __init__(self, fast, naive):
        self._fast, self.predict_one = fast, naive.predict_one
        self.mean_one_nearest = naive.mean_one_nearest
        self.mean_doubt_nearest = naive.mean_doubt_nearest

    def stepper(self, phase=None):
        return self

    def variance(self, inputs):
        return self._fast.variance(inputs)

    def __getattr__(self, name):
        return getattr(self._fast, name)


def skill_array_bytes(model: GeoGP) -> int:
    arrays = [model.demo] + model.gp.predictor.arrays()
    tensors = [t for t in model.gp.model.train_inputs] + [model.gp.model.train_targets]
    return int(sum(a.nbytes for a in arrays) + sum(t.numel() * t.element_size() for t in tensors))


def bench_step(cfg, model_cfg, rng):
    demo = demo_of_length(0, cfg.step.demo_length, rng)
    model = GeoGP(model_cfg).fit(demo)
    x = rng.random(model.gp.X.shape[1])
    naive = NaiveStep(model.gp, model.gp.predictor)
    t_naive = median_time(lambda: naive.predict_one(x), cfg.repeats, cfg.step.calls // 10)
    t_love = median_time(lambda: love_step(model.gp, x), cfg.repeats, cfg.step.calls // 10)
    t_fast = median_time(lambda: model.gp.predictor.predict_one(x), cfg.repeats, cfg.step.calls)
    prompt = demo[: cfg.step.demo_length // 2]
    H = cfg.step.demo_length // 2
    t_roll_fast = median_time(lambda: model.predict(prompt, max_steps=H, stop=False), cfg.repeats)
    return {"train_points": int(len(model.gp.X)), "inputs": int(model.gp.X.shape[1]),
            "naive_step_us": t_naive * 1e6, "fast_step_us": t_fast * 1e6,
            "speedup": t_naive / t_fast,
            "naive_fast_pred_var_step_us": t_love * 1e6, "speedup_vs_fast_pred_var": t_love / t_fast,
            "fast_rollout_step_us": t_roll_fast / H * 1e6}


def bench_latency(cfg, model_cfg, rng):
    c = cfg.latency
    lib = SkillLibrary(model=model_cfg, open_set=None)   # every prompt completes: see _OPEN
    demos = [demo_of_length(i, c.demo_length, rng) for i in range(c.skills)]
    for i, d in enumerate(demos):
        lib.add(f"skill{i}", d)
    target = demos[1]
    prompt = Similarity(1.4, 0.6, np.array([0.2, -0.1])).apply(target[: c.prompt_length])
    t_classify = median_time(lambda: lib.classify(prompt), cfg.repeats)
    t_complete = median_time(lambda: lib.complete(prompt), cfg.repeats)
    skill, pred = lib.complete(prompt)
    H = max(pred.steps, 1)
    model = lib[skill]
    t_naive = median_time(lambda: naive_predict(model, prompt, H), max(3, cfg.repeats // 2))
    return {"skills": c.skills, "demo_length": c.demo_length, "prompt_length": c.prompt_length,
            "classified_as": skill, "expected": "skill1", "rollout_steps": pred.steps,
            "classify_ms": t_classify * 1e3, "complete_ms": t_complete * 1e3,
            "naive_rollout_one_skill_ms": t_naive * 1e3,
            "speedup_vs_naive": t_naive / t_complete}


def bench_fit(cfg, model_cfg, rng):
    """The model's own fit (by default hyperparameters by MAP, p2a.gp.training.TrainSettings) and the
    same with the hyperparameters fixed at their start values."""
    rows = []
    for n in cfg.fit.lengths:
        demo = demo_of_length(2, int(n), rng)
        GeoGP(model_cfg).fit(demo)  # warm-up (first GPyTorch calls)
        # all repeats (a fit takes 0.1-0.7 s): the machine's own drift is as large as a goal's margin
        fit = median_time(lambda d=demo: GeoGP(model_cfg).fit(d), cfg.repeats)
        fixed = median_time(lambda d=demo: GeoGP(model_cfg, train=False).fit(d), cfg.repeats)
        rows.append({"demo_length": int(n), "fit_s": fit, "fit_fixed_s": fixed,
                     "train": OmegaConf.to_container(OmegaConf.create(
                         {"train": GeoGP(model_cfg).config.train}))["train"]})
    return rows


def bench_memory(cfg, model_cfg, rng):
    """Heap growth per skill added to a library, traced by tracemalloc (NumPy arrays and
    Python objects; the resident set size moves by whole arenas and can even shrink), beside
    the bytes of the arrays and tensors a skill holds."""
    import gc
    import tracemalloc

    c = cfg.latency
    demos = [demo_of_length(i, c.demo_length, rng) for i in range(c.skills)]
    lib = SkillLibrary(model=model_cfg, open_set=None)   # every prompt completes: see _OPEN
    lib.add("warm-up", demos[0])
    gc.collect()
    tracemalloc.start()
    before = tracemalloc.get_traced_memory()[0]
    for i, d in enumerate(demos):
        lib.add(f"skill{i}", d)
    gc.collect()
    grown = tracemalloc.get_traced_memory()[0] - before
    tracemalloc.stop()
    return {"skills": c.skills, "heap_per_skill_kib": grown / c.skills / 1024,
            "arrays_per_skill_kib": skill_array_bytes(lib["skill0"]) / 1024}


def bench_long(cfg, model_cfg, out_dir: Path) -> list[dict]:
    from p2a.bench.long_demo import long_demo_rows, plot_long_demo

    c = cfg.long
    experts = (dict(OmegaConf.to_container(c.experts)) if c.experts is not None
               else GeoGP(model_cfg).config.local_experts)
    rows = long_demo_rows(lambda: GeoGP(model_cfg, local_experts=False),
                          [n for n in c.lengths if n <= c.exact_up_to], "one exact GP")
    rows += long_demo_rows(lambda: GeoGP(model_cfg, local_experts={**experts, "above": 1}),
                           list(c.lengths), f"local experts ({experts['size']} windows)")
    plot_long_demo(rows, out_dir / "long_demo.png")
    return rows


def bench_library(cfg, model_cfg, out_dir: Path) -> tuple[list[dict], dict | None]:
    """(g): one library grown through ``sizes``: the 26 single-shape LASA skills, then
    distractors; at each size, every prompt is classified and completed. Returns the rows
    and, with ``library.ceiling``, the rendition ceiling among all the distractors
    (:func:`p2a.bench.distractors.rendition_ceiling`; else None)."""
    from p2a.bench.cases import make_cases, skill_library_demos
    from p2a.bench.distractors import distractors, rendition_ceiling
    from p2a.datasets import lasa

    c = cfg.library
    single = [n for n in lasa.shape_names() if not n.startswith(lasa.MIXED_PREFIX)]
    demos = skill_library_demos()
    cases = make_cases(single, fractions=[0.5], jitter=[0.0], seed=int(cfg.seed),
                       max_targets=c.prompts_per_shape)
    lib = SkillLibrary(model=model_cfg, open_set=None)   # every prompt completes: see _OPEN
    for n in single:
        lib.add(n, demos[n])
    rivals = distractors(max(c.sizes) - len(single), seed=int(cfg.seed))
    extra = iter(rivals)
    rows = []
    for size in sorted(set([len(single), *c.sizes])):
        add_times = []
        while len(lib) < size:
            name, d = next(extra)
            t0 = time.perf_counter()
            lib.add(name, d)
            add_times.append(time.perf_counter() - t0)
        times, right = [], 0
        for case in cases:
            t0 = time.perf_counter()
            skill, _ = lib.complete(case.prompt)
            times.append(time.perf_counter() - t0)
            right += skill == case.shape
        rows.append({"skills": len(lib), "prompts": len(cases), "top1": right / len(cases),
                     "complete_ms": float(np.median(times) * 1e3),
                     "add_skill_s": float(np.median(add_times)) if add_times else None,
                     "indexed": len(lib) > lib.index_settings["above"]})
        log.info("library of %d: top-1 %.3f, classify + complete %.1f ms", len(lib),
                 rows[-1]["top1"], rows[-1]["complete_ms"])
    ceiling = None
    if c.ceiling:
        ceiling = rendition_ceiling(cases, [d for _, d in rivals], lib[single[0]].alignment)
        log.info("rendition ceiling among %d distractors: %.3f (the reference demo: %.3f)",
                 ceiling["rivals"], ceiling["ceiling"], ceiling["reference"])
    _plot_library(rows, out_dir / "library_size.png", ceiling)
    return rows, ceiling


def bench_few_shot(cfg, model_cfg, rng) -> dict:
    """(h): fit time of ``renditions`` LASA demos of ``shape`` (and of its first alone); (b)'s
    library of ``skills`` skills, each of whose renditions is its bundled demo placed anew
    (:func:`demo_of_length`); ``learn`` times for each round that adds one rendition to every
    skill; classify + complete at K = 1 and at K = ``renditions``."""
    from p2a.datasets import lasa

    c = cfg.few_shot
    K, n = int(c.renditions), int(c.demo_length)
    demos = lasa.load_shape(c.shape, n_samples=n)[:K]
    if len(demos) < K:
        raise ValueError(f"LASA shape {c.shape!r} has {len(demos)} demos, fewer than {K}")
    fit_k = median_time(lambda: GeoGP(model_cfg).fit(demos), cfg.repeats)
    fit_1 = median_time(lambda: GeoGP(model_cfg).fit(demos[0]), cfg.repeats)

    lib = SkillLibrary(model=model_cfg, open_set=None)   # every prompt completes: see _OPEN
    renditions = [[demo_of_length(i, n, rng) for _ in range(K)] for i in range(int(c.skills))]
    for i, r in enumerate(renditions):
        lib.add(f"skill{i}", r[0])
    prompt = Similarity(1.4, 0.6, np.array([0.2, -0.1])).apply(renditions[1][0][: c.prompt_length])

    def takeover(k: int) -> dict:
        skill, pred = lib.complete(prompt)
        return {"renditions": k, "classified_as": skill, "rollout_steps": pred.steps,
                "classify_ms": median_time(lambda: lib.classify(prompt), cfg.repeats) * 1e3,
                "complete_ms": median_time(lambda: lib.complete(prompt), cfg.repeats) * 1e3}

    rows = [takeover(1)]
    learn = []
    for k in range(1, K):   # round k: every skill learns rendition k + 1 (0-based k)
        times = []
        for i, r in enumerate(renditions):
            t0 = time.perf_counter()
            got = lib.learn(f"skill{i}", r[k])
            times.append(time.perf_counter() - t0)
            if got != k + 1:
                raise RuntimeError(f"skill{i} has {got} renditions after learning, not {k + 1}")
        learn.append({"renditions_after": k + 1, "learned": len(times),
                      "learn_s": float(np.median(times))})
    rows.append(takeover(K))
    return {"shape": str(c.shape), "renditions": K, "demo_length": n, "skills": len(lib),
            "prompt_length": int(c.prompt_length), "expected": "skill1",
            "fit_s": fit_k, "fit_one_s": fit_1, "learn": learn, "takeover": rows,
            "complete_ratio": rows[1]["complete_ms"] / rows[0]["complete_ms"]}


def _plot_library(rows, path, ceiling=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = [r["skills"] for r in rows]
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.5))
    axes[0].plot(n, [r["complete_ms"] for r in rows], "o-")
    axes[0].axhline(50, color="k", ls=":", lw=1, label="one 20 Hz sample")
    axes[0].set(xscale="log", xlabel="skills in the library", ylabel="classify + complete (ms)",
                title="Time")
    axes[0].legend(fontsize=8)
    axes[1].plot(n, [r["top1"] for r in rows], "o-")
    if ceiling is not None:   # it holds for the largest library, whose distractors it used
        axes[1].plot([n[-1]], [ceiling["ceiling"]], "k*", ms=10,
                     label="ceiling: the best rendition of each shape")
        axes[1].axhline(rows[0]["top1"] - 0.02, color="k", ls=":", lw=1,
                        label=f"{n[0]} skills' top-1 − 2 points")
        axes[1].legend(fontsize=8, loc="lower left")
    axes[1].set(xscale="log", xlabel="skills in the library (26 LASA + distractors)",
                ylabel="top-1, half prompts of other demos", ylim=(0, 1), title="Accuracy")
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def bench_controller(cfg):
    try:
        from p2a.sim.physics.timing import control_step_timings
    except ImportError as exc:  # the simulator is an optional part of this benchmark
        return {"skipped": f"p2a.sim not available: {exc}"}
    return control_step_timings(steps=int(cfg.controller.steps),
                                repeats=int(cfg.controller.blocks))


def markdown(results: dict) -> str:
    a, b = results["step"], results["latency"]
    lines = [
        "| measure | value |", "|---|---|",
        f"| (a) one step, naive GPyTorch call | {a['naive_step_us']:.0f} µs |",
        f"| (a) one step, GPyTorch with fast_pred_var | {a['naive_fast_pred_var_step_us']:.0f} µs |",
        f"| (a) one step, fast path | {a['fast_step_us']:.1f} µs ({a['speedup']:.0f}× faster than "
        f"naive, {a['speedup_vs_fast_pred_var']:.0f}× than fast_pred_var) |",
        f"| (a) one rollout step, all included | {a['fast_rollout_step_us']:.0f} µs |",
        f"| (b) classify, {b['skills']} skills | {b['classify_ms']:.1f} ms |",
        f"| (b) classify + complete ({b['rollout_steps']} steps) | {b['complete_ms']:.1f} ms |",
        f"| (b) naive rollout of one skill, same length | {b['naive_rollout_one_skill_ms']:.0f} ms "
        f"({b['speedup_vs_naive']:.0f}× slower than classify + complete) |",
    ]
    for r in results["fit"]:
        lines.append(f"| (c) fit, {r['demo_length']}-sample demo | {r['fit_s'] * 1e3:.0f} ms "
                     f"(hyperparameters by MAP); {r['fit_fixed_s'] * 1e3:.0f} ms fixed |")
    for backend, d in results.get("controller", {}).get("backends", {}).items():
        lines.append(f"| (d) 1 kHz step, {backend} controller + physics | "
                     f"{d['control_step_us']:.0f} µs = {d['ratio']:.1f}× the bare physics step "
                     f"({d['physics_step_us']:.0f} µs); law alone {d['control_law_us']:.0f} µs, "
                     f"{d['control_law_rebuilt_us']:.0f} µs with the gain matrix rebuilt, at "
                     f"{d['model_evaluations_per_step']:.2f} model evaluations a step; "
                     f"real-time factor {d['real_time_factor']:.1f}; drawing a circle at 0.1 m/s "
                     f"{d['drawing_step_us']:.0f} µs = {d['drawing_ratio']:.1f}×, "
                     f"{d['drawing_model_evaluations_per_step']:.2f} model evaluations a step |")
    for r in results.get("long", []):
        lines.append(f"| (f) {r['demo_length']}-sample demo, {r['model']} | fit "
                     f"{r['fit_s']:.2f} s + predict {r['predict_s']:.2f} s, peak "
                     f"{r['peak_traced_mib']:.0f} MiB traced, shape error "
                     f"{100 * r['shape_error']:.2f} % ({r['steps']}/{r['horizon']} steps) |")
    for r in results.get("library", []):
        add = "" if r["add_skill_s"] is None else f", adding a skill {r['add_skill_s'] * 1e3:.0f} ms"
        lines.append(f"| (g) library of {r['skills']} skills{' (indexed)' if r['indexed'] else ''}"
                     f" | classify + complete {r['complete_ms']:.1f} ms, top-1 {r['top1']:.3f} "
                     f"on {r['prompts']} prompts{add} |")
    ceiling = results.get("library_ceiling")
    if ceiling:
        lines.append(f"| (g) rendition ceiling among {ceiling['rivals']} distractors | top-1 at most "
                     f"{ceiling['ceiling']:.3f} for any choice of each shape's demo, "
                     f"{ceiling['reference']:.3f} with the library's; {ceiling['prompts']} prompts |")
    h = results.get("few_shot")
    if h:
        lines.append(f"| (h) fit, {h['renditions']} renditions of {h['demo_length']} samples "
                     f"(LASA {h['shape']}) | {h['fit_s'] * 1e3:.0f} ms; one of them "
                     f"{h['fit_one_s'] * 1e3:.0f} ms |")
        for r in h["learn"]:
            lines.append(f"| (h) learn rendition {r['renditions_after']}, library of "
                         f"{h['skills']} skills | {r['learn_s'] * 1e3:.0f} ms "
                         f"(median of {r['learned']}) |")
        for r in h["takeover"]:
            lines.append(f"| (h) classify + complete, {h['skills']} skills of K = "
                         f"{r['renditions']} ({r['rollout_steps']} steps) | "
                         f"{r['complete_ms']:.1f} ms (classify {r['classify_ms']:.1f} ms) |")
        lines.append(f"| (h) classify + complete, K = {h['renditions']} / K = 1 | "
                     f"{h['complete_ratio']:.2f}× |")
    m = results["memory"]
    lines.append(f"| (e) memory per skill | {m['heap_per_skill_kib']:.0f} KiB traced heap "
                 f"({m['arrays_per_skill_kib']:.0f} KiB of arrays) |")
    return "\n".join(lines)


@hydra.main(config_path="../conf", config_name="perf", version_base=None)
def main(cfg: DictConfig) -> dict:
    checked(cfg)
    rng = np.random.default_rng(cfg.seed)
    model_cfg = OmegaConf.to_container(cfg.model)
    results = {"machine": {"cpu_count": os.cpu_count(), "python": platform.python_version(),
                           "platform": platform.platform()}}
    log.info("(a) rollout step")
    results["step"] = bench_step(cfg, model_cfg, rng)
    log.info("(b) takeover latency")
    results["latency"] = bench_latency(cfg, model_cfg, rng)
    log.info("(c) fit time")
    results["fit"] = bench_fit(cfg, model_cfg, rng)
    log.info("(e) memory")
    results["memory"] = bench_memory(cfg, model_cfg, rng)
    if cfg.controller.enabled:
        log.info("(d) controller")
        results["controller"] = bench_controller(cfg)
    out_dir = Path(hydra.core.hydra_config.HydraConfig.get().runtime.output_dir)
    if cfg.long.enabled:
        log.info("(f) long demonstrations")
        results["long"] = bench_long(cfg, model_cfg, out_dir)
    if cfg.library.enabled:
        log.info("(g) library size")
        results["library"], results["library_ceiling"] = bench_library(cfg, model_cfg, out_dir)
    if cfg.few_shot.enabled:
        log.info("(h) few-shot skills")
        results["few_shot"] = bench_few_shot(cfg, model_cfg, rng)
    (out_dir / cfg.output).write_text(json.dumps(results, indent=2))
    table = markdown(results)
    (out_dir / "perf.md").write_text(table + "\n")
    print(table)
    print(f"saved {out_dir / cfg.output}")
    return results


if __name__ == "__main__":
    main()
