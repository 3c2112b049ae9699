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

#: (i) run tiny: (b)'s 4 skills of 120 samples, 2 LASA shapes + 2 distractors with one prompt
#: each, 3 Latin characters prompted by 2 drawers
GOALS_SMALL = ["goals.demo_length=120", "goals.library_shapes=2", "goals.library_skills=4",
               "goals.prompts_per_shape=1", "goals.characters=3", "goals.drawers=[8,20]"]


def test_perf_small_run_writes_json(tmp_path):
    out = tmp_path / "perf"
    args = [f"hydra.run.dir={out}", "repeats=2", "step.calls=20", "latency.skills=4",
            "fit.lengths=[120]", "controller.steps=200", "controller.blocks=2",
            "long.lengths=[700]",
            "long.exact_up_to=700", "library.sizes=[30]",
            "library.prompts_per_shape=1", "few_shot.demo_length=120", *GOALS_SMALL]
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
    check_goals(res, md)


def _positive(*values) -> bool:
    return all(isinstance(v, (int, float)) and math.isfinite(v) and v > 0 for v in values)


def check_goals(res: dict, md: str) -> None:
    """(i) of the small run: the machine line, g1 … g3's records, and goal rows whose verdicts
    follow from their values."""
    from experiments.perf import GOAL_BOUNDS, verdict

    m = res["machine"]
    assert m["cpu"] and m["cpu_count"] >= 1 and m["python"] and m["numpy"]
    assert len(m["load_average_start"]) == 3 and isinstance(m["other_load"], bool)
    assert md.startswith("Machine: ") and f"{m['cpu_count']} logical cores" in md.splitlines()[0]
    g1, g2, g3 = (res["goals"][k] for k in ("few_shot", "library", "omniglot"))
    assert (g1["skills"], g1["renditions"]) == (4, 3)
    assert g1["k1"]["renditions"] == 1 and g1["k"]["renditions"] == 3
    assert g1["k"]["classified_as"] == g1["expected"]
    assert _positive(g1["k1"]["complete_ms"], g1["k"]["complete_ms"], g1["ratio"])
    assert abs(g1["ratio"] - g1["k"]["complete_ms"] / g1["k1"]["complete_ms"]) < 1e-9
    assert (g2["skills"], g2["shapes"], g2["renditions"], g2["prompts"]) == (4, 2, 3, 2)
    assert _positive(g2["complete_ms"], g2["complete_p90_ms"]) and 0 <= g2["top1"] <= 1
    assert (g3["alphabet"], g3["characters"], g3["preset"]) == ("Latin", 3, "people")
    assert g3["prompts"] == 6 and 0 <= g3["correct"] <= g3["committed"] <= g3["prompts"]
    if g3["committed"]:
        assert _positive(g3["complete_ms"]) and g3["complete_p90_ms"] >= g3["complete_ms"]
    else:
        assert g3["complete_ms"] is None
    rows = res["goals"]["rows"]
    assert [r["goal"] for r in rows] == ["g1", "g1", "g2", "g2", "g3", "g4", "g4"]
    for r in rows:
        assert r["bound"] == GOAL_BOUNDS[r["key"]] and r["verdict"] == verdict(r["value"], r["bound"])
        assert f"(i) {r['goal']}: {r['measure']} |" in md and f": {r['verdict']} |" in md
        if r["value"] is not None:
            assert _positive(r["value"]) and r["verdict"] in ("met", "not met")
    assert rows[5]["value"] == res["few_shot"]["fit_s"]
    assert rows[6]["value"] == max(x["learn_s"] for x in res["few_shot"]["learn"])


def test_verdict_follows_the_value():
    from experiments.perf import verdict

    assert verdict(25.0, 25) == "met" and verdict(0.1, 25) == "met"
    assert verdict(25.01, 25) == "not met" and verdict(3.0, 1.5) == "not met"
    for missing in (None, float("nan"), float("inf")):
        assert verdict(missing, 25) == "not measured"


def _results(k1_ms, k_ms, g2_ms, g3_ms, fit_s=None, learn_s=()) -> dict:
    """A run's results with only what :func:`experiments.perf.goal_rows` reads."""
    goals = {"few_shot": {"skills": 30, "renditions": 3, "k1": {"complete_ms": k1_ms},
                          "k": {"complete_ms": k_ms}, "ratio": k_ms / k1_ms},
             "library": {"skills": 1000, "shapes": 26, "renditions": 3, "prompts": 52,
                         "top1": 0.5, "complete_ms": g2_ms},
             "omniglot": {"alphabet": "Latin", "characters": 26, "renditions": 3,
                          "preset": "people", "committed": 0 if g3_ms is None else 5,
                          "prompts": 40, "complete_ms": g3_ms, "complete_p90_ms": g3_ms}}
    res = {"goals": goals}
    if fit_s is not None:
        res["few_shot"] = {"renditions": 3, "demo_length": 200, "fit_s": fit_s,
                           "learn": [{"renditions_after": i + 2, "learn_s": t}
                                     for i, t in enumerate(learn_s)]}
    return res


def test_goal_rows_verdicts_from_values():
    from experiments.perf import goal_rows, goals_markdown

    def verdicts(res):
        return {r["key"]: r["verdict"] for r in goal_rows(res)}

    met = verdicts(_results(15.0, 20.0, 25.0, 12.0, fit_s=0.2, learn_s=(0.05, 0.1)))
    assert set(met.values()) == {"met"}   # 20 <= 25, 1.33 <= 1.5, 25 <= 50 and 1.67 <= 2, ...
    missed = verdicts(_results(10.0, 30.0, 60.0, 25.0, fit_s=0.4, learn_s=(0.1, 0.3)))
    assert set(missed.values()) == {"not met"}   # 30 > 25, 3 > 1.5, 60 > 50, 6 > 2, 25 > 20, ...
    # g2 fast but more than twice g1's K = 1; the slowest learning round decides g4
    mixed = verdicts(_results(20.0, 24.0, 45.0, None, fit_s=0.3, learn_s=(0.25, 0.1)))
    assert mixed == {"g1_ms": "met", "g1_ratio": "met", "g2_ms": "met", "g2_ratio": "not met",
                     "g3_ms": "not measured", "g4_fit_s": "met", "g4_learn_s": "not met"}
    off = goal_rows(_results(20.0, 24.0, 45.0, 12.0))   # (h) off: no g4 values
    assert [r["verdict"] for r in off if r["goal"] == "g4"] == ["not measured"] * 2
    table = goals_markdown(off)
    assert "| 24.0 ms | ≤ 25 ms: met |" in table and "| — | ≤ 0.3 s: not measured |" in table


def test_machine_line():
    from experiments.perf import machine, machine_line

    m = machine()
    assert m["cpu_count"] >= 1 and m["usable_cores"] >= 1 and m["numpy"]
    assert "no other load" in machine_line({**m, "other_load": False})
    assert "other load present" in machine_line({**m, "other_load": True})



def test_goals_settings_are_checked():
    import pytest
    from omegaconf import OmegaConf

    from experiments.perf import PerfApp
    from p2a.config import checked

    base = OmegaConf.structured(PerfApp)
    assert checked(base).goals.library_skills == 1000 and checked(base).goals.enabled
    for bad in ({"alphabet": "Sanskrit"}, {"fraction": 1.0}, {"renditions": 1},
                {"prompt_repeats": 0}):
        with pytest.raises(SystemExit, match="goals"):
            checked(OmegaConf.merge(base, {"goals": bad}))
