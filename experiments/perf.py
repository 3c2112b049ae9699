"""Speed and memory of p2a's prediction path, measured.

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
(i) the real-time goals of few-shot skills, all measured in this one run: g1 (h)'s library
of ``latency.skills`` skills at K = 1 and K = 3; g2 the 26 LASA shapes of K renditions among
distractors, 1000 skills in all; g3 an Omniglot dev-half alphabet of K drawers' renditions (the people study's
preset and settings), complete time of the prompts that commit; g4 (h)'s fit and learn. Each
goal row says met / not met from its measured value (:func:`verdict`, :data:`GOAL_BOUNDS`).
The machine (CPU, cores, versions, the load average at the start) heads the table.

    python -m experiments.perf long.enabled=false controller.enabled=false library.enabled=false
    python -m experiments.perf goals.library_skills=100 goals.alphabet=Greek

All numbers are medians over ``repeats``; ratios come from the same run.
"""

from __future__ import annotations

import json
import logging
import math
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
class Goals:
    """(i) the real-time goals of few-shot skills, measured in one run. g1: (h)'s library of ``skills`` skills
    (:func:`few_shot_library`) at K = 1 and K = ``renditions``. g2: the LASA single-shape sets
    (the first ``library_shapes``; None: all 26) of K renditions (demos 0 … K−1) and
    distractors up to ``library_skills``, ``open_set=None``, ``prompts_per_shape`` prompts of
    the shapes' other demos (from demo K on) cut at ``fraction``. g3: one Omniglot dev-half
    ``alphabet`` (its first ``characters``; None: all), each character from K drawers'
    joined drawings from the people study's reference drawer on, model ``preset`` and its
    open-set rule, prompts of the other drawers (``drawers``; None: all) cut at ``fraction``.
    Each g2 / g3 prompt: one untimed completion, then the median of ``prompt_repeats``."""

    enabled: bool = True
    renditions: int = 3
    skills: int = "${latency.skills}"
    demo_length: int = "${latency.demo_length}"
    prompt_length: int = "${latency.prompt_length}"
    library_skills: int = 1000
    library_shapes: int | None = None
    prompts_per_shape: int = 2
    fraction: float = 0.5
    prompt_repeats: int = 3
    alphabet: str = "Latin"
    characters: int | None = None
    drawers: list[int] | None = None
    preset: str = "people"

    def __post_init__(self):
        from p2a.datasets.omniglot import DEV_ALPHABETS

        if self.renditions < 2:
            raise ValueError(f"goals.renditions must be at least 2, got {self.renditions}")
        if self.alphabet not in DEV_ALPHABETS:
            raise ValueError(f"goals.alphabet must be a dev-half alphabet {list(DEV_ALPHABETS)}, "
                             f"got {self.alphabet!r}")
        if not 0 < self.fraction < 1:
            raise ValueError(f"goals.fraction must lie in (0, 1), got {self.fraction}")
        for name in ("prompts_per_shape", "prompt_repeats", "library_skills"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"goals.{name} must be at least 1, got {getattr(self, name)}")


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
    goals: Goals = field(default_factory=Goals)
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

    lib, renditions, prompt = few_shot_library(model_cfg, int(c.skills), n, K,
                                               int(c.prompt_length), rng)
    rows = [takeover_row(lib, prompt, 1, cfg.repeats)]
    learn = []
    for k in range(1, K):   # round k: every skill learns rendition k + 1 (0-based k)
        learn.append({"renditions_after": k + 1, "learned": len(renditions),
                      "learn_s": float(np.median(learn_round(lib, renditions, k)))})
    rows.append(takeover_row(lib, prompt, K, cfg.repeats))
    return {"shape": str(c.shape), "renditions": K, "demo_length": n, "skills": len(lib),
            "prompt_length": int(c.prompt_length), "expected": "skill1",
            "fit_s": fit_k, "fit_one_s": fit_1, "learn": learn, "takeover": rows,
            "complete_ratio": rows[1]["complete_ms"] / rows[0]["complete_ms"]}


def few_shot_library(model_cfg, skills: int, n: int, K: int, prompt_length: int, rng):
    """(b)'s library for few-shot timings: ``skills`` skills (``open_set=None``), each of whose
    K renditions is its bundled demo placed anew (:func:`demo_of_length`, ``n`` samples); each
    skill holds its first rendition. Returns ``(library, renditions, prompt)``, the prompt the
    first ``prompt_length`` samples of skill1's first rendition, moved."""
    lib = SkillLibrary(model=model_cfg, open_set=None)   # every prompt completes: see _OPEN
    renditions = [[demo_of_length(i, n, rng) for _ in range(K)] for i in range(skills)]
    for i, r in enumerate(renditions):
        lib.add(f"skill{i}", r[0])
    prompt = Similarity(1.4, 0.6, np.array([0.2, -0.1])).apply(renditions[1][0][:prompt_length])
    return lib, renditions, prompt


def learn_round(lib, renditions, k: int) -> list[float]:
    """Every skill ``skill<i>`` of :func:`few_shot_library` learns its rendition k (0-based);
    each learn's seconds."""
    times = []
    for i, r in enumerate(renditions):
        t0 = time.perf_counter()
        got = lib.learn(f"skill{i}", r[k])
        times.append(time.perf_counter() - t0)
        if got != k + 1:
            raise RuntimeError(f"skill{i} has {got} renditions after learning, not {k + 1}")
    return times


def takeover_row(lib, prompt, k: int, repeats: int) -> dict:
    """classify and classify + complete of ``prompt`` on ``lib`` (skills of ``k`` renditions):
    medians over ``repeats`` in ms, with the answer."""
    skill, pred = lib.complete(prompt)
    return {"renditions": k, "classified_as": skill, "rollout_steps": pred.steps,
            "classify_ms": median_time(lambda: lib.classify(prompt), repeats) * 1e3,
            "complete_ms": median_time(lambda: lib.complete(prompt), repeats) * 1e3}


#: (i)'s goals: a measured value meets its goal when it is at most the bound
GOAL_BOUNDS = {"g1_ms": 25.0, "g1_ratio": 1.5, "g2_ms": 50.0, "g2_ratio": 2.0, "g3_ms": 20.0,
               "g4_fit_s": 0.3, "g4_learn_s": 0.2}

#: a 1-minute load average at the start at least this high (in busy cores) counts as other load
OTHER_LOAD = 0.5


def machine() -> dict:
    """The machine the numbers come from: CPU model (``/proc/cpuinfo``, else
    :mod:`platform`), logical and usable cores, Python / NumPy / torch versions and torch's
    threads, and the load average (1, 5, 15 min) now, with ``other_load`` when the last
    minute's is at least :data:`OTHER_LOAD`."""
    import torch

    cpu = platform.processor() or platform.machine()
    try:
        names = [line.split(":", 1)[1].strip() for line in
                 Path("/proc/cpuinfo").read_text().splitlines() if line.startswith("model name")]
        cpu = names[0] if names else cpu
    except OSError:
        pass
    load = list(os.getloadavg()) if hasattr(os, "getloadavg") else [float("nan")] * 3
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return {"cpu": cpu, "cpu_count": os.cpu_count(), "usable_cores": usable,
            "python": platform.python_version(), "numpy": np.__version__,
            "torch": torch.__version__, "torch_threads": torch.get_num_threads(),
            "platform": platform.platform(), "load_average_start": load,
            "other_load": bool(load[0] >= OTHER_LOAD)}


def machine_line(m: dict) -> str:
    """One line for the table's head: what :func:`machine` found."""
    load = m.get("load_average_start", [float("nan")])
    state = "other load present" if m.get("other_load") else "no other load"
    end = m.get("load_average_end")
    after = f", {end[0]:.2f} at the end" if end else ""
    return (f"Machine: {m.get('cpu', '?')}, {m.get('cpu_count')} logical cores "
            f"({m.get('usable_cores')} usable), Python {m.get('python')}, NumPy "
            f"{m.get('numpy', '?')}, torch {m.get('torch', '?')} ({m.get('torch_threads')} "
            f"threads); load average {load[0]:.2f} at the start ({state}){after}.")


def goal_few_shot(cfg, model_cfg, rng) -> dict:
    """(i) g1: classify + complete on :func:`few_shot_library` at K = 1, then after every
    skill has learned up to K renditions; ``ratio``: K over 1."""
    c = cfg.goals
    K = int(c.renditions)
    lib, renditions, prompt = few_shot_library(model_cfg, int(c.skills), int(c.demo_length), K,
                                               int(c.prompt_length), rng)
    one = takeover_row(lib, prompt, 1, cfg.repeats)
    for k in range(1, K):
        learn_round(lib, renditions, k)
    many = takeover_row(lib, prompt, K, cfg.repeats)
    return {"skills": len(lib), "renditions": K, "expected": "skill1", "k1": one, "k": many,
            "ratio": many["complete_ms"] / one["complete_ms"],
            "profile": stage_profile(lib, prompt, many["complete_ms"], cfg.repeats)}


def _stages() -> list[tuple[str, object]]:
    """(i)'s profile: the stages of a classify + complete, each a function whose cumulative
    time is the stage's (indented: part of the stage above)."""
    from p2a.alignment.procrustes import ProcrustesAlignment
    from p2a.model import batched, renditions, rollout

    return [("classify", SkillLibrary.classify),
            ("  aligning every rendition of every skill (align_many)", ProcrustesAlignment.align_many),
            ("complete after classify (the renditions' prediction)", GeoGP._predict_renditions),
            ("  each rendition's prompt in its demo frame (_plan)", GeoGP._plan),
            ("  the rollout loop (roll_out)", batched.roll_out),
            ("    the GP, all lanes at once (_BatchedMeans)", batched._BatchedMeans.__call__),
            ("    the float step, lane by lane (FeatureStep.advance)", rollout.FeatureStep.advance),
            ("    decoding, lane by lane (PositionDecoder.one_floats)", rollout.PositionDecoder.one_floats),
            ("    the stopping rule, lane by lane (EndTest.step)", rollout.EndTest.step),
            ("    the variances, one solve a lane and output (_result)", batched._Loop._result),
            ("  back at the prompt's pace, landed, tube inputs (_predicted)", GeoGP._predicted),
            ("  combining the renditions (combine)", renditions.combine)]


def stage_profile(lib, prompt, total_ms: float, repeats: int) -> list[dict]:
    """Where the time of ``lib.complete(prompt)`` goes: cProfile's cumulative time of each
    of :func:`_stages`, as a share of the profiled total, and that share of the unprofiled
    median ``total_ms`` (cProfile slows small calls more than large ones, so the shares are
    estimates)."""
    import cProfile
    import pstats

    profiler = cProfile.Profile()
    profiler.enable()
    for _ in range(max(int(repeats), 1)):
        lib.complete(prompt)
    profiler.disable()
    stats = pstats.Stats(profiler).stats          # (file, line, name) -> (cc, nc, tt, ct, callers)
    whole = sum(tt for _, _, tt, _, _ in stats.values())
    rows = []
    for label, fn in _stages():
        code = fn.__code__
        ct = stats.get((code.co_filename, code.co_firstlineno, code.co_name), (0, 0, 0.0, 0.0))[3]
        rows.append({"stage": label, "share": ct / whole, "ms": total_ms * ct / whole})
    return rows


def profile_markdown(rows: list[dict], total_ms: float) -> str:
    """(i)'s profile table."""
    lines = [f"| where a K = 3 classify + complete's {total_ms:.1f} ms go | share | ms |",
             "|---|---|---|"]
    lines += [f"| {r['stage'].replace('  ', '&nbsp;&nbsp;')} | {100 * r['share']:.0f} % | "
              f"{r['ms']:.1f} |" for r in rows]
    return "\n".join(lines)


def prompt_ms(lib, prompt, repeats: int) -> tuple[str, float]:
    """``lib.complete(prompt)`` once untimed (its answer), then the median of ``repeats`` in ms."""
    skill, _ = lib.complete(prompt)
    times = []
    for _ in range(int(repeats)):
        t0 = time.perf_counter()
        lib.complete(prompt)
        times.append(time.perf_counter() - t0)
    return skill, float(np.median(times) * 1e3)


def goal_library(cfg, model_cfg) -> dict:
    """(i) g2: the LASA single-shape sets of K renditions among distractors (one rendition
    each) up to ``library_skills``, ``open_set=None``; classify + complete of the shapes'
    other demos (from demo K on) cut at ``fraction``: the median over prompts, and top-1."""
    from p2a.bench.cases import make_cases
    from p2a.bench.distractors import distractors
    from p2a.datasets import lasa

    c = cfg.goals
    K = int(c.renditions)
    single = [n for n in lasa.shape_names() if not n.startswith(lasa.MIXED_PREFIX)]
    single = single if c.library_shapes is None else single[: int(c.library_shapes)]
    if int(c.library_skills) < len(single):
        raise ValueError(f"goals.library_skills={c.library_skills} cannot hold {len(single)} shapes")
    lib = SkillLibrary(model=model_cfg, open_set=None)   # every prompt completes: see _OPEN
    for name in single:
        lib.add(name, lasa.load_shape(name)[:K])
    t0 = time.perf_counter()
    for name, demo in distractors(int(c.library_skills) - len(single), seed=int(cfg.seed)):
        lib.add(name, demo)
    fit_s = time.perf_counter() - t0
    every = [case for case in make_cases(single, fractions=[float(c.fraction)], jitter=[0.0],
                                         seed=int(cfg.seed)) if case.demo >= K]
    cases = [case for name in single
             for case in [x for x in every if x.shape == name][: int(c.prompts_per_shape)]]
    answers = [prompt_ms(lib, case.prompt, c.prompt_repeats) for case in cases]
    times = [ms for _, ms in answers]
    return {"skills": len(lib), "shapes": len(single), "renditions": K, "prompts": len(cases),
            "fraction": float(c.fraction), "distractors_fit_s": fit_s,
            "indexed": len(lib) > lib.index_settings["above"],
            "top1": float(np.mean([s == case.shape for (s, _), case in zip(answers, cases)])),
            "complete_ms": float(np.median(times)),
            "complete_p90_ms": float(np.percentile(times, 90))}


def goal_omniglot(cfg) -> dict:
    """(i) g3: one Omniglot dev-half alphabet as the people study builds its recognition
    libraries (:func:`p2a.bench.people.recognition_cases`, joined drawings, its reference
    drawer, turn and ``rotation_prior``; model ``preset`` with its own open-set rule), each
    character of K renditions; classify + complete of the prompts that commit."""
    from experiments.people import PeopleApp, _open_set_of
    from p2a.bench.people import recognition_cases
    from p2a.datasets.omniglot import load_omniglot

    c, people = cfg.goals, PeopleApp()
    K = int(c.renditions)
    drawers = None if c.drawers is None else [int(d) for d in c.drawers]
    ((alphabet, skills, prompts),) = recognition_cases(
        load_omniglot(), "dev", [float(c.fraction)], first=people.reference, k=K,
        drawers=drawers, alphabets=[str(c.alphabet)], seed=int(cfg.seed),
        max_turn=np.deg2rad(people.max_turn_deg))
    kept = list(skills)[: None if c.characters is None else int(c.characters)]
    prompts = [p for p in prompts if p["character"] in set(kept)]
    rule = _open_set_of(str(c.preset))
    lib = SkillLibrary(model=str(c.preset), open_set=rule, rotation_prior=people.rotation_prior)
    for name in kept:
        lib.add(name, skills[name] if len(skills[name]) > 1 else skills[name][0])
    committed = [p for p in prompts if lib.classify(p["prompt"]).committed]
    answers = [prompt_ms(lib, p["prompt"], c.prompt_repeats) for p in committed]
    times = [ms for _, ms in answers]
    return {"alphabet": alphabet, "characters": len(kept), "renditions": K,
            "preset": str(c.preset), "open_set": rule, "rotation_prior": people.rotation_prior,
            "fraction": float(c.fraction), "prompts": len(prompts), "committed": len(committed),
            "correct": sum(s == p["character"] for (s, _), p in zip(answers, committed)),
            "complete_ms": float(np.median(times)) if times else None,   # none committed
            "complete_p90_ms": float(np.percentile(times, 90)) if times else None}


def bench_goals(cfg, model_cfg, rng) -> dict:
    """(i): g1, g2 and g3 in this run (g4 is read from (h) by :func:`goal_rows`)."""
    out = {"few_shot": goal_few_shot(cfg, model_cfg, rng)}
    log.info("(i) g2: library of %d skills", int(cfg.goals.library_skills))
    out["library"] = goal_library(cfg, model_cfg)
    log.info("(i) g3: Omniglot %s", cfg.goals.alphabet)
    out["omniglot"] = goal_omniglot(cfg)
    return out


def verdict(value, bound: float) -> str:
    """``"met"`` when ``value`` is at most ``bound``, ``"not met"`` when above it, ``"not
    measured"`` when there is no finite value.

    >>> verdict(24.9, 25), verdict(25.1, 25), verdict(float("nan"), 25), verdict(None, 1)
    ('met', 'not met', 'not measured', 'not measured')
    """
    if value is None or not math.isfinite(float(value)):
        return "not measured"
    return "met" if float(value) <= float(bound) else "not met"


def goal_rows(results: dict) -> list[dict]:
    """(i)'s goal rows from the run's ``results`` (``goals``; g4 from ``few_shot``, (h)):
    ``goal``, ``measure``, ``value``, ``unit``, ``bound``, ``key`` (of :data:`GOAL_BOUNDS`),
    ``verdict``."""
    g, h, rows = results["goals"], results.get("few_shot"), []

    def row(goal, key, measure, value, unit):
        rows.append({"goal": goal, "key": key, "measure": measure, "value": value, "unit": unit,
                     "bound": GOAL_BOUNDS[key], "verdict": verdict(value, GOAL_BOUNDS[key])})

    g1, g2, g3 = g["few_shot"], g["library"], g["omniglot"]
    K = g1["renditions"]
    row("g1", "g1_ms", f"classify + complete, {g1['skills']} skills of K = {K}",
        g1["k"]["complete_ms"], "ms")
    row("g1", "g1_ratio", f"classify + complete, K = {K} / K = 1 ({g1['k1']['complete_ms']:.1f} ms)",
        g1["ratio"], "×")
    what = f"{g2['skills']} skills ({g2['shapes']} LASA shapes of K = {g2['renditions']})"
    row("g2", "g2_ms", f"classify + complete, {what}, median of {g2['prompts']} prompts "
        f"(top-1 {g2['top1']:.3f})", g2["complete_ms"], "ms")
    row("g2", "g2_ratio", f"the same / g1's {g1['skills']} skills of K = 1",
        g2["complete_ms"] / g1["k1"]["complete_ms"], "×")
    row("g3", "g3_ms", f"complete of committed prompts, Omniglot {g3['alphabet']} "
        f"({g3['characters']} characters of K = {g3['renditions']}, preset {g3['preset']}): "
        f"{g3['committed']} of {g3['prompts']} committed, p90 {_number(g3['complete_p90_ms'], 'ms')}",
        g3["complete_ms"], "ms")
    if h:
        row("g4", "g4_fit_s", f"fit, {h['renditions']} × {h['demo_length']} samples, from (h)",
            h["fit_s"], "s")
        slowest = max(h["learn"], key=lambda r: r["learn_s"])
        row("g4", "g4_learn_s", f"learn rendition {slowest['renditions_after']}, from (h) (the slowest "
            f"round)", slowest["learn_s"], "s")
    else:
        row("g4", "g4_fit_s", "fit of K renditions: (h) off", None, "s")
        row("g4", "g4_learn_s", "learn: (h) off", None, "s")
    return rows


def _number(value, unit: str) -> str:
    """``value`` in ``unit`` (ms to 0.1, × to 0.01, s to 0.001); "—" if not finite."""
    if value is None or not math.isfinite(float(value)):
        return "—"
    digits = {"ms": 1, "×": 2, "s": 3}.get(unit, 3)
    return f"{float(value):.{digits}f}{'' if unit == '×' else ' '}{unit}"


def goals_markdown(rows: list[dict]) -> str:
    """(i)'s table: one row per goal, its measured value, and the bound with its verdict."""
    lines = ["| (i) goal | value | goal |", "|---|---|---|"]
    for r in rows:
        bound = f"{r['bound']:g}{'' if r['unit'] == '×' else ' '}{r['unit']}"
        lines.append(f"| (i) {r['goal']}: {r['measure']} | {_number(r['value'], r['unit'])} | "
                     f"≤ {bound}: {r['verdict']} |")
    return "\n".join(lines)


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


def few_shot_markdown(h: dict) -> list[str]:
    """(h)'s rows of the table."""
    lines = [f"| (h) fit, {h['renditions']} renditions of {h['demo_length']} samples "
             f"(LASA {h['shape']}) | {h['fit_s'] * 1e3:.0f} ms; one of them "
             f"{h['fit_one_s'] * 1e3:.0f} ms |"]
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
    return lines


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
    if results.get("few_shot"):
        lines += few_shot_markdown(results["few_shot"])
    m = results["memory"]
    lines.append(f"| (e) memory per skill | {m['heap_per_skill_kib']:.0f} KiB traced heap "
                 f"({m['arrays_per_skill_kib']:.0f} KiB of arrays) |")
    head = machine_line(results["machine"]) + "\n\n" if "machine" in results else ""
    tail = ("\n\n" + goals_markdown(results["goals"]["rows"])
            if "rows" in results.get("goals", {}) else "")
    g1 = results.get("goals", {}).get("few_shot", {})
    if g1.get("profile"):
        tail += "\n\n" + profile_markdown(g1["profile"], g1["k"]["complete_ms"])
    return head + "\n".join(lines) + tail


@hydra.main(config_path="../conf", config_name="perf", version_base=None)
def main(cfg: DictConfig) -> dict:
    checked(cfg)
    rng = np.random.default_rng(cfg.seed)
    model_cfg = OmegaConf.to_container(cfg.model)
    results = {"machine": machine()}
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
    if cfg.goals.enabled:
        log.info("(i) goals")
        results["goals"] = bench_goals(cfg, model_cfg, rng)
        results["goals"]["rows"] = goal_rows(results)
    results["machine"]["load_average_end"] = (list(os.getloadavg())
                                              if hasattr(os, "getloadavg") else None)
    (out_dir / cfg.output).write_text(json.dumps(results, indent=2))
    table = markdown(results)
    (out_dir / "perf.md").write_text(table + "\n")
    print(table)
    print(f"saved {out_dir / cfg.output}")
    return results


if __name__ == "__main__":
    main()
