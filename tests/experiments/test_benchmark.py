"""Tiny benchmark runs: one job, a 2-job joblib multirun + summarise, shards, configs."""

import csv
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from hydra.utils import instantiate

ROOT = Path(__file__).resolve().parents[2]
CONF = str(ROOT / "conf")
TINY = ["benchmark.shapes=[Angle]", "benchmark.max_targets=1", "benchmark.fractions=[0.3,0.5]",
        "benchmark.jitter=[0.0]", "classify.jitter=[0.0]", "progress=false"]


def _run(args, timeout=120):
    env = dict(os.environ, MPLBACKEND="Agg", OMP_NUM_THREADS="1")
    proc = subprocess.run([sys.executable, *args], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=timeout)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return proc


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_tiny_benchmark_writes_sane_outputs(tmp_path):
    out = tmp_path / "run"
    _run(["-m", "experiments.benchmark", "model=geogp", *TINY, f"hydra.run.dir={out}"])
    for name in ("cases.csv", "classification.csv", "summary.md", "results.json",
                 "config.yaml", "method.json", "gallery.json", "error_vs_fraction.png",
                 "classification_vs_fraction.png", "gallery.png", ".hydra/config.yaml"):
        assert (out / name).is_file(), name
    rows = _rows(out / "cases.csv")
    assert len(rows) == 2
    for r in rows:
        assert r["error"] == "" and r["method"] == "geogp" and r["shape"] == "Angle"
        se, E, t = float(r["shape_error"]), float(r["E"]), float(r["time_s"])
        assert math.isfinite(se) and se >= 0 and E >= 0 and math.isfinite(t) and int(r["steps"]) > 0
    cls = _rows(out / "classification.csv")
    assert len(cls) == 2 and all(r["library_size"] == "30" for r in cls)
    assert all(r["predicted"] for r in cls)
    assert "GeoGP (default)" in (out / "summary.md").read_text()
    res = json.loads((out / "results.json").read_text())
    med = res["completion"]["geogp"]["dev"]["shape_error"]["median"]
    # Angle is a dev shape: the summary's median is the median of the two rows written
    assert med == pytest.approx(float(np.median([float(r["shape_error"]) for r in rows])), rel=1e-12)


def test_two_job_joblib_multirun_then_summarise(tmp_path):
    sweep = tmp_path / "multi"
    _run(["-m", "experiments.benchmark", "-m", "model=procrustes_replay,dmp",
          "benchmark.shapes=[Angle,Line]", "benchmark.max_targets=1",
          "benchmark.fractions=[0.3]", "benchmark.jitter=[0.0]", "progress=false",
          f"hydra.sweep.dir={sweep}"], timeout=180)
    jobs = sorted(p.parent for p in sweep.rglob("cases.csv"))
    assert [j.name for j in jobs] == ["0_procrustes_replay_shard0", "1_dmp_shard0"]
    assert "joblib" in (sweep / "multirun.yaml").read_text().lower()
    out = tmp_path / "sum"
    _run(["-m", "experiments.summarise", f"inputs=[{sweep}]", f"hydra.run.dir={out}"])
    merged = _rows(out / "cases.csv")
    assert len(merged) == 4 and {r["method"] for r in merged} == {"procrustes_replay", "dmp"}
    text = (out / "summary.md").read_text()
    assert "ProcrustesReplay" in text and "DMP (oracle goal)" in text
    assert "dev half" in text and "test half" in text
    assert (out / "error_vs_fraction.png").is_file() and (out / "gallery.png").is_file()
    snippet = (out / "readme_snippet.md").read_text()
    assert "python -m experiments.benchmark -m model=procrustes_replay,dmp" in snippet


def _cfg(overrides, hydra_cfg=False):
    with initialize_config_dir(config_dir=CONF, version_base=None):
        return compose("benchmark", overrides=overrides, return_hydra_config=hydra_cfg)


def test_shards_split_the_shape_selection():
    from experiments.benchmark import select_cases

    seen = []
    for i in range(3):
        cfg = _cfg(["benchmark.shapes=dev", "benchmark.shard.count=3",
                    f"benchmark.shard.index={i}", "benchmark.max_targets=1",
                    "benchmark.fractions=[0.3]", "benchmark.jitter=[0.0]"])
        cases, shapes = select_cases(cfg)
        assert {c.shape for c in cases} == set(shapes)
        seen += shapes
    from p2a.datasets.lasa import split_halves

    assert sorted(seen) == split_halves()["dev"]
    cfg = _cfg(["benchmark.shapes=[Angle]", "benchmark.max_cases=5"])
    assert len(select_cases(cfg)[0]) == 5


@pytest.mark.parametrize("name,cls", [("geogp_paper", "GeoGP"), ("geogp", "GeoGP"),
                                      ("cartesian_gp", "CartesianGP"),
                                      ("procrustes_replay", "ProcrustesReplay"),
                                      ("dmp", "DMPPeer")])
def test_every_model_config_builds(name, cls):
    method = instantiate(_cfg([f"model={name}"]).model)
    assert method.name == name
    assert type(method.make()).__name__ == cls
    assert method.oracle_goal == (name == "dmp")


def test_kernel_and_alignment_groups_override_only_geogp_default():
    m = instantiate(_cfg(["model=geogp", "alignment=paper", "kernel=rbf_trained"]).model)
    assert m.model["alignment"]["name"] == "paper" and m.model["train"] is True
    assert m.make().alignment.name == "paper"
    plain = instantiate(_cfg(["model=geogp"]).model)
    assert "alignment" not in plain.model and plain.model["preset"] == "default"
    paper = instantiate(_cfg(["model=geogp_paper", "alignment=procrustes"]).model)
    assert paper.make().alignment.name == "paper"


def test_slurm_launcher_config_is_documented():
    text = (ROOT / "conf/hydra/launcher/slurm.yaml").read_text()
    assert "submitit_slurm" in text and "python -m experiments.benchmark -m" in text


def test_slurm_launcher_composes():
    import hydra_plugins.hydra_submitit_launcher  # noqa: F401  (the slurm extra, in dev)

    cfg = _cfg(["hydra/launcher=slurm"], hydra_cfg=True)
    assert "submitit" in cfg.hydra.launcher._target_.lower()
    assert cfg.hydra.launcher.cpus_per_task == 2


def test_variants_get_their_own_method_name():
    from experiments.benchmark import variant_of

    assert variant_of({"model": "geogp", "kernel": None, "alignment": None}) == ""
    assert variant_of({"kernel": "rbf_trained", "alignment": "paper"}) == \
        "alignment=paper,kernel=rbf_trained"
    from p2a.bench.summary import methods_in

    rows = [{"method": m} for m in ("dmp", "geogp[kernel=x]", "geogp", "geogp_paper", "zz")]
    assert methods_in(rows) == ["geogp_paper", "geogp", "geogp[kernel=x]", "dmp", "zz"]
