"""The README's quickstart and checkpoint examples run as written and print what their\ncomments say."""

import contextlib
import io
import re
from pathlib import Path

import matplotlib
import numpy as np

README = Path(__file__).resolve().parents[1] / "README.md"
PRINTED = re.compile(r"^(print\(.*\))\s+#\s*(.+)$")     # a print and what it prints


def _blocks(heading: str) -> list[str]:
    text = README.read_text()
    section = text.split(f"## {heading}", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```python\n(.*?)```", section, flags=re.S)


def test_quickstart_runs_and_prints_what_it_says(tmp_path, monkeypatch):
    matplotlib.use("Agg")
    monkeypatch.chdir(tmp_path)                 # the checkpoint block writes two files
    blocks = _blocks("Quickstart")
    assert len(blocks) >= 3
    blocks += _blocks("Checkpoints")
    namespace: dict = {}
    for block in blocks:
        said = [m.group(2) for m in map(PRINTED.match, block.splitlines()) if m]
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            exec(compile(block, str(README), "exec"), namespace)
        printed = out.getvalue().splitlines()
        for expected in said:   # "218 converged 1.5", "0.0017 m next, ...", "130 converged (129 remain)"
            words = expected.split(" (")[0].split()
            assert any(line.split()[:len(words)] == words for line in printed), (expected, printed)
    assert (tmp_path / "skills.pt").exists() and (tmp_path / "treble_clef.pt").exists()
    # run in order, the blocks save what they say: the treble clef, not the 3-D block's knot
    from p2a import GeoGP
    from p2a.datasets.demos import load_demo

    assert np.array_equal(GeoGP.load(tmp_path / "treble_clef.pt").demo, load_demo("treble_clef"))
    assert namespace["model"].predict(namespace["prompt"]).steps == 218
    assert sorted(namespace["lib"].names) == ["alpha", "s", "treble_clef"]
