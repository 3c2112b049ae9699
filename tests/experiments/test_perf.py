"""The perf benchmark, run small: it writes its JSON and table with sane numbers."""

import json
import math
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_perf_small_run_writes_json(tmp_path):
    out = tmp_path / "perf"
    args = [f"hydra.run.dir={out}", "repeats=2", "step.calls=20", "latency.skills=4",
            "fit.lengths=[120]", "controller.steps=200", "controller.blocks=2",
            "long.lengths=[700]",
            "long.exact_up_to=700", "long.experts.size=300", "library.sizes=[30]",
            "library.prompts_per_shape=1"]
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, "-m", "experiments.perf", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    res = json.loads((out / "perf.json").read_text())
    a, b = res["step"], res["latency"]
    assert a["fast_step_us"] > 0 and a["naive_step_us"] > a["fast_step_us"]
    assert b["classified_as"] == b["expected"] and b["rollout_steps"] > 0
    assert 0 < b["classify_ms"] and 0 < b["complete_ms"] and math.isfinite(b["speedup_vs_naive"])
    assert res["fit"][0]["demo_length"] == 120 and res["fit"][0]["fit_fixed_s"] > 0
    assert res["memory"]["arrays_per_skill_kib"] > 0
    md = (out / "perf.md").read_text()
    assert "(a) one step" in md and "× the bare physics step" in md
    d = res["controller"]["backends"]["torch"]
    assert d["ratio"] > 1 and d["control_step_us"] > d["physics_step_us"] > 0
    assert d["drawing_ratio"] > 1 and d["drawing_step_us"] > 0
    # drawing moves the joints: M and J are evaluated more often than while holding
    assert d["drawing_model_evaluations_per_step"] > d["model_evaluations_per_step"]
    # the world's default: M and J evaluated one step in model_every while the arm holds still
    from p2a.sim.world_config import WorldConfig
    every = WorldConfig().robot["model_every"]
    assert every > 1 and abs(d["model_evaluations_per_step"] - 1 / every) < 0.01
    exact, local = res["long"]
    assert exact["model"] == "one exact GP" and local["model"].startswith("local experts")
    for r in (exact, local):
        assert r["demo_length"] == 700 and r["peak_traced_mib"] > 0 and r["shape_error"] < 0.02
    assert (out / "long_demo.png").stat().st_size > 0
    lib = res["library"]
    assert [r["skills"] for r in lib] == [26, 30] and lib[1]["add_skill_s"] > 0
    assert all(0 <= r["top1"] <= 1 and r["complete_ms"] > 0 for r in lib)
    assert (out / "library_size.png").stat().st_size > 0
    ceiling = res["library_ceiling"]
    assert ceiling["prompts"] == 26 and ceiling["rivals"] == 4 and 0 <= ceiling["ceiling"] <= 1
    assert len(ceiling["best_rival"]) == 26 and "rendition ceiling among 4" in md
