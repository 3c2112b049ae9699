"""The paper's simulation study, run small: outputs exist and hold sane numbers."""

import csv
import json
import math
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _run(args, timeout=120):
    env = dict(os.environ, MPLBACKEND="Agg", OMP_NUM_THREADS="1")
    proc = subprocess.run([sys.executable, "-m", "experiments.simulate", *args], cwd=ROOT,
                          env=env, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]


def test_simulate_bundled_demo(tmp_path):
    out = tmp_path / "sim"
    _run([f"hydra.run.dir={out}"])
    for name in ("trajectories.png", "errors.png", "errors.csv", "errors.json", "config.yaml"):
        assert (out / name).is_file(), name
    res = json.loads((out / "errors.json").read_text())["results"]
    assert set(res) == {"translation", "scaling", "rotation"}
    for by_method in res.values():
        assert set(by_method) == {"geogp", "exact_gp"}
        for v in by_method.values():
            assert math.isfinite(v["E"]) and v["E"] >= 0 and v["steps"] > 0
            assert math.isfinite(v["shape_error"]) and v["shape_error"] >= 0
    # GeoGP is equivariant: a pure shift and a pure turn (both scale 1) give the same E
    g = {t: res[t]["geogp"]["E"] for t in res}
    assert math.isclose(g["translation"], g["rotation"], rel_tol=1e-4, abs_tol=1e-9)
    with open(out / "errors.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert {r["transform"] for r in rows} == set(res)
    last = [r for r in rows if r["transform"] == "scaling" and r["method"] == "geogp"
            and r["E"] not in ("", "nan")][-1]
    assert math.isclose(float(last["E"]), res["scaling"]["geogp"]["E"], rel_tol=1e-6)


def test_simulate_lasa_demo_with_geogp_default(tmp_path):
    out = tmp_path / "sim"
    _run([f"hydra.run.dir={out}", "demo.source=lasa", "demo.name=Sshape",
          "model@models.geogp=geogp", "prompt.fraction=0.3"])
    res = json.loads((out / "errors.json").read_text())["results"]
    assert res["rotation"]["geogp"]["label"] == "GeoGP (default)"
    assert all(math.isfinite(v["geogp"]["shape_error"]) for v in res.values())
