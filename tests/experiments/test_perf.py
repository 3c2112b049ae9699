"""The perf benchmark, run small: it writes its JSON and table.

Timings are what the benchmark measures and prints, not what this test judges: it checks
the records' shape and the counted (not timed) numbers."""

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
            "long.exact_up_to=700", "library.sizes=[30]",
            "library.prompts_per_shape=1", "few_shot.demo_length=120"]
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, "-m", "experiments.perf", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    res = json.loads((out / "perf.json").read_text())
    a, b = res["step"], res["latency"]
    assert math.isfinite(a["fast_step_us"]) and math.isfinite(a["naive_step_us"])
    assert b["classified_as"] == b["expected"] and b["rollout_steps"] > 0
    assert all(math.isfinite(b[k]) for k in ("classify_ms", "complete_ms", "speedup_vs_naive"))
    assert res["fit"][0]["demo_length"] == 120 and math.isfinite(res["fit"][0]["fit_fixed_s"])
    assert res["memory"]["arrays_per_skill_kib"] > 0
    md = (out / "perf.md").read_text()
    assert "(a) one step" in md and "× the bare physics step" in md
    d = res["controller"]["backends"]["torch"]
    assert all(math.isfinite(d[k]) for k in ("ratio", "control_step_us", "physics_step_us",
                                              "drawing_ratio", "drawing_step_us"))
    # drawing moves the joints: M and J are evaluated more often than while holding
    assert d["drawing_model_evaluations_per_step"] > d["model_evaluations_per_step"]
    # the world's default: M and J evaluated one step in model_every while the arm holds still
    from p2a.sim.physics.world_config import WorldConfig
    every = WorldConfig().robot["model_every"]
    assert every > 1 and abs(d["model_evaluations_per_step"] - 1 / every) < 0.01
    exact, local = res["long"]
    assert exact["model"] == "one exact GP" and local["model"].startswith("local experts")
    for r in (exact, local):
        assert r["demo_length"] == 700 and r["peak_traced_mib"] > 0 and r["shape_error"] < 0.02
    assert (out / "long_demo.png").stat().st_size > 0
    lib = res["library"]
    assert [r["skills"] for r in lib] == [26, 30] and math.isfinite(lib[1]["add_skill_s"])
    # one prompt per single-shape LASA set (26): top-1 is a count of right answers over 26
    for r in lib:
        assert r["prompts"] == 26 and math.isfinite(r["complete_ms"])
        right = r["top1"] * 26
        assert abs(right - round(right)) < 1e-9 and 0 <= round(right) <= 26
    assert (out / "library_size.png").stat().st_size > 0
    ceiling = res["library_ceiling"]
    assert ceiling["prompts"] == 26 and ceiling["rivals"] == 4
    for share in (ceiling["ceiling"], ceiling["reference"]):
        assert abs(share * 26 - round(share * 26)) < 1e-9 and 0 <= share <= 1
    # the ceiling is the best choice of each shape's demo, the library's own among them
    assert ceiling["ceiling"] >= ceiling["reference"]
    assert len(ceiling["best_rival"]) == 26 and "rendition ceiling among 4" in md
    # (h): 3 renditions; (b)'s 4 skills learn renditions 2 and 3, each skill once a round
    h = res["few_shot"]
    assert (h["renditions"], h["skills"], h["demo_length"]) == (3, 4, 120)
    assert [(r["renditions_after"], r["learned"]) for r in h["learn"]] == [(2, 4), (3, 4)]
    assert [r["renditions"] for r in h["takeover"]] == [1, 3]
    for r in h["takeover"]:
        assert r["classified_as"] == h["expected"] and r["rollout_steps"] > 0
    timed = [h["fit_s"], h["fit_one_s"], h["complete_ratio"]] + [r["learn_s"] for r in h["learn"]]
    timed += [r[k] for r in h["takeover"] for k in ("classify_ms", "complete_ms")]
    assert all(math.isfinite(t) and t > 0 for t in timed)
    assert "(h) classify + complete, 4 skills of K = 3" in md
