"""The extension points of docs/extending.md, used the way that page says: a toy predictor
added only through the Predictor protocol, a toy alignment added only by defining its class.
Each is run end to end through the skill library, the benchmark library and the calibration.
The page's own examples (a predictor, an alignment, a scenario) run as written."""

from __future__ import annotations

import contextlib
import io
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from p2a.alignment.base import ALIGNMENTS, Alignment, AlignmentStrategy, make_alignment, register_alignment
from p2a.alignment.procrustes import ProcrustesAlignment
from p2a.bench.cases import make_cases
from p2a.bench.method import Method
from p2a.bench.runner import build_library, run_classification, run_completion, tube_records
from p2a.datasets import lasa
from p2a.datasets.demos import load_demo
from p2a.geometry.paths import path_length
from p2a.geometry.similarity import Similarity
from p2a.model.geogp import GeoGP
from p2a.prediction import Prediction
from p2a.predictors import CartesianGP, DMPPeer, MultiReferenceReplay, ProcrustesReplay, ProMPPeer
from p2a.predictors.base import Predictor, check_predictor
from p2a.skills.library import SkillLibrary
from p2a.uncertainty import TubeInputs, coverage, fit_calibration, load_calibration, scores
from p2a.validation import as_trajectory


# ------------------------------------------------------------------ the toy predictor
class ShiftReplay:
    """Replay the demo's rest, translated so that it starts at the prompt's end: the prompt
    of k samples is taken as the demo's first k."""

    def __init__(self, calibration=None, tube: bool = True):
        self.calibration = None if calibration is None else load_calibration(calibration)
        self.tube = tube
        self.demo = None

    def fit(self, demo):
        self.demo = as_trajectory(demo, "demonstration", min_len=3)
        return self

    def predict(self, prompt, max_steps=None, stop=True):
        prompt = as_trajectory(prompt, "prompt", min_len=2, dim=self.demo.shape[1])
        k = min(len(prompt), len(self.demo) - 1)
        rest = self.demo[k:] - self.demo[k - 1] + prompt[-1]
        if max_steps is not None:
            rest = rest[:max_steps]
        inputs = TubeInputs.build(prompt, rest, 0.0, np.zeros(len(rest))) if self.tube else None
        return Prediction(rest, np.zeros_like(rest), "converged",
                          Similarity.identity(rest.shape[1]), {"alignment": "none"}, inputs,
                          self.calibration)


TOY = f"{__name__}.ShiftReplay"


# ------------------------------------------------------------------ the toy alignment
class CentroidAlignment(AlignmentStrategy):
    """Translation only: the prompt's centroid against the centroid of the demo's first k
    samples (k the prompt's length)."""

    name = "toy"

    def __init__(self, prefix: float = 1.0):
        self.prefix = float(prefix)

    def align(self, demo, prompt):
        n = max(2, min(len(demo), int(round(self.prefix * len(prompt)))))
        shift = prompt.mean(axis=0) - demo[:n].mean(axis=0)
        T = Similarity(1.0, 0.0 if demo.shape[1] == 2 else np.eye(3), shift)
        m = min(n, len(prompt))
        misfit = np.linalg.norm(prompt[:m] - T.apply(demo[:m]), axis=1).mean()
        return Alignment(T, float(misfit / path_length(prompt)), n, {"alignment": self.name})


# ------------------------------------------------------------------ the protocol
def test_geogp_and_every_peer_are_predictors_and_other_things_are_not():
    for model in (GeoGP(), ProcrustesReplay(), CartesianGP(), DMPPeer(), ProMPPeer(),
                  MultiReferenceReplay(), ShiftReplay()):
        assert isinstance(model, Predictor), type(model).__name__
    for bad in (object(), ShiftReplay, "p2a.GeoGP"):
        with pytest.raises(ValueError, match="not a Predictor"):
            check_predictor(bad)
    with pytest.raises(ValueError, match="not a Predictor"):
        Method("bad", {"_target_": "p2a.geometry.similarity.Similarity"}).make()


def test_the_dmp_returns_a_prediction_and_needs_its_oracle_goal():
    demo = load_demo("s")
    dmp = DMPPeer().fit(demo)
    pred = dmp.predict(demo[:50], goal=demo[-1])
    assert isinstance(pred, Prediction) and pred.steps == len(demo) - 50
    with pytest.raises(ValueError, match="goal"):
        dmp.predict(demo[:50])


# ------------------------------------------------------------------ the toy predictor, end to end
def test_a_toy_predictor_in_a_skill_library_adds_classifies_and_completes():
    s, alpha = load_demo("s"), load_demo("alpha")
    prompt = 2.0 * s[:90] + 0.1
    for model in (ShiftReplay, {"_target_": TOY}, ShiftReplay()):
        lib = SkillLibrary(model=model)
        lib.add("alpha", alpha)
        lib.add("s", s)
        assert isinstance(lib["s"], ShiftReplay) and lib.dim == 2
        c = lib.classify(prompt)
        # the toy has no alignment: the library's own (Procrustes) found the scale
        assert c.skill == "s" and not c.ambiguous
        assert c.alignments["s"].transform.scale == pytest.approx(2.0, rel=1e-6)
        skill, pred = lib.complete(prompt)
        assert skill == "s" and pred.info["classification"].skill == "s"
        np.testing.assert_array_equal(pred.positions, s[90:] - s[89] + prompt[-1])
    # one demonstration per fit: learning a second refits on a list, which the toy refuses
    with pytest.raises(ValueError):
        lib.learn("s", s[::2])
    assert lib.renditions("s") == 1
    with pytest.raises(ValueError, match="only a library of GeoGP skills"):
        lib.state()


def test_a_skill_library_classifies_a_toy_predictor_with_the_alignment_it_is_given():
    lib = SkillLibrary(model=ShiftReplay, alignment={"name": "paper"})
    lib.add("alpha", load_demo("alpha"))
    lib.add("s", load_demo("s"))
    c = lib.classify(1.5 * load_demo("alpha")[:70])
    assert c.skill == "alpha" and c.alignments["alpha"].info["alignment"] == "paper"
    with pytest.raises(ValueError, match="other than GeoGP"):
        SkillLibrary(alignment="paper")


def _cases():
    return make_cases(["Angle", "Sshape"], fractions=[0.3, 0.5], jitter=[0.0], max_targets=2)


def test_a_toy_predictor_runs_through_the_benchmark_library():
    cases = _cases()
    method = Method("toy", {"_target_": TOY}, classify=True)
    rows, kept = run_completion(method, cases, progress=False, keep={cases[0].case_id})
    assert len(rows) == len(cases) and all(r["error"] == "" for r in rows)
    for row, case in zip(rows, cases):
        assert row["steps"] == len(case.reference_demo) - case.k      # the toy's own horizon
        assert np.isfinite(row["E"]) and np.isnan(row["found_scale_ratio"])  # no alignment
    expected = cases[0].reference_demo[cases[0].k:] - cases[0].reference_demo[cases[0].k - 1]
    np.testing.assert_allclose(kept[cases[0].case_id], expected + cases[0].prompt[-1])
    # the skill-library study builds the toy from the same node
    assert method.library == {"_target_": TOY}
    library = build_library(method, {n: lasa.load_shape(n)[0] for n in ("Angle", "Sshape", "Worm")})
    assert all(isinstance(library[n], ShiftReplay) for n in library.names)
    half = [c for c in cases if c.fraction == 0.5]   # (at 0.3 plain Procrustes mixes S and Worm)
    crow = run_classification(method, library, half, progress=False)
    assert [(r["error"], r["correct"], r["rank"]) for r in crow] == [("", True, 1)] * len(half)


def test_a_toy_predictor_is_calibrated_by_the_calibration_library_code():
    cases = _cases()
    neutral = {"name": "uncalibrated", "coef": [0.0] * 4, "levels": [0.5], "quantiles": [1.0]}
    records = tube_records(Method("toy", {"_target_": TOY, "calibration": neutral}), cases)
    assert len(records) == len(cases)
    cal = fit_calibration(records, "toy")
    a, b = zip(*(scores(r["positions"], cal.sigma(r["inputs"]), r["truth"]) for r in records))
    # the conformal quantile makes the mean of the two coverages the nominal level
    assert np.mean(coverage(np.concatenate(a), np.concatenate(b), cal.quantile(0.9))) == \
        pytest.approx(0.9, abs=0.02)
    case = cases[0]
    pred = ShiftReplay(calibration=cal.to_dict()).fit(case.reference_demo).predict(case.prompt)
    assert pred.tube(0.9).shape == (pred.steps,) and np.all(pred.tube(0.9) > 0)
    with pytest.raises(ValueError, match="no tube_inputs"):
        tube_records(Method("bare", {"_target_": TOY, "tube": False}), cases[:1])


# ------------------------------------------------------------------ the toy alignment
def test_defining_an_alignment_class_registers_it_and_only_its_own_name():
    assert ALIGNMENTS["toy"] is CentroidAlignment
    assert make_alignment({"name": "toy", "prefix": 0.5}).prefix == 0.5

    class Tuned(ProcrustesAlignment):   # no name of its own: registers nothing
        pass

    assert ALIGNMENTS["procrustes"] is ProcrustesAlignment
    register_alignment(CentroidAlignment, "toy_alias")   # the older way still works
    assert isinstance(make_alignment("toy_alias"), CentroidAlignment)
    assert isinstance(make_alignment(f"{__name__}.CentroidAlignment"), CentroidAlignment)
    with pytest.raises(ValueError, match="unknown alignment"):
        make_alignment("no_such_alignment")
    with pytest.raises(ValueError, match="not an AlignmentStrategy"):
        make_alignment("p2a.geometry.similarity.Similarity")


def test_geogp_uses_a_toy_alignment_named_in_its_config():
    demo = load_demo("alpha")
    model = GeoGP.from_config({"preset": "default", "alignment": {"name": "toy"}}).fit(demo)
    assert isinstance(model.alignment, CentroidAlignment)
    shift = np.array([0.3, -0.2])
    prompt = demo[:60]
    here, there = model.predict(prompt), model.predict(prompt + shift)
    assert there.transform.scale == 1.0
    np.testing.assert_allclose(there.transform.translation - here.transform.translation, shift,
                               atol=1e-12)
    np.testing.assert_allclose(there.positions, here.positions + shift, atol=1e-9)
    # through a benchmark method's model node, as conf/alignment/<name>.yaml would select it
    built = Method("g", {"_target_": "p2a.GeoGP", "alignment": {"name": "toy"}}).make()
    assert isinstance(built.alignment, CentroidAlignment)


def test_a_skill_library_classifies_with_a_toy_alignment():
    s, alpha = load_demo("s"), load_demo("alpha")
    shift = np.array([0.5, 0.25])
    lib = SkillLibrary(model={"alignment": {"name": "toy"}})       # GeoGP skills
    lib.add("alpha", alpha)
    lib.add("s", s)
    c = lib.classify(s[:80] + shift)
    assert c.skill == "s" and c.alignments["s"].info["alignment"] == "toy"
    assert c.scores["s"] == pytest.approx(0.0, abs=1e-12)   # a shifted prefix fits exactly
    skill, pred = lib.complete(s[:80] + shift)
    assert skill == "s" and pred.transform.scale == 1.0
    peers = SkillLibrary(model=ShiftReplay, alignment="toy")       # a toy predictor's skills
    peers.add("alpha", alpha)
    peers.add("s", s)
    assert peers.classify(alpha[:50] - shift).skill == "alpha"


# ------------------------------------------------------------------ docs/extending.md runs as written
DOC = Path(__file__).resolve().parents[1] / "docs" / "extending.md"
PRINT = re.compile(r"^print\(.*\)\s+#\s*(.+)$")


def _section(title: str) -> str:
    return DOC.read_text().split(f"## {title}\n", 1)[1].split("\n## ", 1)[0]


@pytest.mark.parametrize("title, module", [("A new predictor", "shift_replay"),
                                           ("A new alignment", "centroid")])
def test_the_page_examples_run_and_print_what_they_say(title, module, tmp_path, monkeypatch):
    text = _section(title)
    first, *uses = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert f"`mypkg/{module}.py`" in text
    (tmp_path / "mypkg").mkdir()
    (tmp_path / "mypkg" / "__init__.py").write_text("")
    (tmp_path / "mypkg" / f"{module}.py").write_text(first)
    monkeypatch.syspath_prepend(str(tmp_path))
    for name in [m for m in sys.modules if m == "mypkg" or m.startswith("mypkg.")]:
        monkeypatch.delitem(sys.modules, name)
    namespace: dict = {}
    for block in uses:
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            exec(compile(block, str(DOC), "exec"), namespace)
        said = [m.group(1).strip() for m in map(PRINT.match, block.splitlines()) if m]
        assert out.getvalue().splitlines() == said
    (node,) = [yaml.safe_load(y) for y in re.findall(r"```yaml\n(.*?)```", text, flags=re.S)]
    if module == "centroid":        # conf/alignment/centroid.yaml
        assert type(make_alignment(node)).__name__ == "CentroidAlignment"
    else:                           # conf/model/shift_replay.yaml
        method = Method(**{k: v for k, v in node.items() if not k.startswith("_")})
        assert type(method.make()).__name__ == "ShiftReplay" and method.library == node["model"]


def test_the_page_scenario_runs_from_python_and_from_its_launcher(tmp_path, monkeypatch):
    """The scenario section's module, its Python use (a full run) and its launcher (the
    command line composes the registered schema and checks the override before simulating)."""
    text = _section("A new scenario")
    module, use = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    (launcher,) = re.findall(r"```text\n# run_line.py\n(.*?)```", text, flags=re.S)
    (tmp_path / "mypkg").mkdir()
    (tmp_path / "mypkg" / "__init__.py").write_text("")
    (tmp_path / "mypkg" / "line.py").write_text(module)
    monkeypatch.syspath_prepend(str(tmp_path))
    for name in [m for m in sys.modules if m == "mypkg" or m.startswith("mypkg.")]:
        monkeypatch.delitem(sys.modules, name)
    from p2a.sim.scenarios.base import REGISTRY

    monkeypatch.setitem(REGISTRY, "line", None)     # the page's scenario is gone afterwards
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(use, str(DOC), "exec"), {})
    said = [m.group(1).strip() for m in map(PRINT.match, map(str.strip, use.splitlines())) if m]
    assert out.getvalue().splitlines() == said and len(said) == 2
    (tmp_path / "run_line.py").write_text(launcher)
    proc = subprocess.run([sys.executable, "run_line.py", "scenario=line", "scenario.length=0.5",
                           f"hydra.run.dir={tmp_path / 'run'}"], cwd=tmp_path, text=True,
                          capture_output=True, timeout=300,
                          env={**os.environ, "PYTHONPATH": str(tmp_path), "MPLBACKEND": "Agg"})
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert proc.stderr.strip().splitlines() == ["error: scenario.length=0.5 must be in (0, 0.2]"]
