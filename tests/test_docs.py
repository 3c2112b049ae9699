"""The docs a newcomer reads: a short README that reaches the six things looked for first, no
development log in the README or docs/, and a metrics.json reference that names every key a
takeover writes (and no key it does not)."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
DOCS = {p.name: p.read_text() for p in sorted((ROOT / "docs").glob("*.md"))}

#: what a new user looks for first, and a word each README heading for it must hold
LOOKED_FOR = {"install": "install", "their own data": "own data", "recognise and complete": "recognise",
              "checkpoints": "checkpoint", "the takeover and its outputs": "takeover", "a sweep": "sweep"}

#: development history: commit hashes, scratch paths, issue and stop numbers
HISTORY = [re.compile(r"`[0-9a-f]{7,12}`"), re.compile(r"/tmp/"), re.compile(r"\bissue #?\d+", re.I),
           re.compile(r"\bstop \d+\b", re.I), re.compile(r"\bscratch\b", re.I)]


def _documented_keys() -> set[str]:
    keys = set()
    for row in re.findall(r"^\| (`[^|]+`) \|", DOCS["metrics.md"], re.M):
        keys |= set(re.findall(r"`([a-z_]+)`", row))
    return keys


def test_readme_is_short_and_reaches_what_a_newcomer_looks_for():
    assert len(README.splitlines()) <= 300
    headings = [h.lower() for h in re.findall(r"^#{2,3} (.+)$", README, re.M)]
    missing = [what for what, word in LOOKED_FOR.items() if not any(word in h for h in headings)]
    assert missing == [], f"no README heading for {missing}; headings: {headings}"


def test_no_development_log_in_the_readme_or_the_docs():
    found = [(name, m.group(0)) for name, text in [("README.md", README), *DOCS.items()]
             for pattern in HISTORY for m in pattern.finditer(text)]
    assert found == []


def test_the_history_patterns_catch_what_they_are_for():
    planted = "fixed in `3f2a9c1` (issue #12, stop 31), see /tmp/scratch.py"
    assert sum(bool(p.search(planted)) for p in HISTORY) == len(HISTORY)


def test_metrics_reference_names_every_key_a_takeover_writes(tmp_path):
    """A short passive run's keys are all documented; the keys only the other scenarios
    write are documented and still written somewhere in p2a.sim."""
    env = dict(os.environ, MPLBACKEND="Agg")
    cmd = [sys.executable, "-m", "experiments.takeover", f"hydra.run.dir={tmp_path}",
           "scenario.demo=s", "scenario.draw_demo=false", "scenario.cut_fraction=0.35",
           "scenario.truncate=5"]
    subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300, check=True)
    written = set(json.loads((tmp_path / "metrics.json").read_text()))
    documented = _documented_keys()
    assert written - documented == set(), "undocumented metrics.json keys"
    source = "\n".join(p.read_text() for p in (ROOT / "p2a" / "sim").rglob("*.py"))
    stale = {k for k in documented - written if not re.search(rf"\b{k}\b", source)}
    assert stale == set(), "documented keys no takeover writes"
