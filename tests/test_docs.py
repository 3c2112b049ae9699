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
           re.compile(r"\bstop \d+\b", re.I), re.compile(r"\bscratch\b", re.I),
           re.compile(r"\bused to\b", re.I), re.compile(r"\bfirst version\b", re.I),
           re.compile(r"\b(?:was|were) changed\b", re.I)]

#: LASA's demonstrations (and our corpora's) are repetitions of a pattern, not people's: the
#: data set names no person. "What a person drew" (the operator using p2a) stays allowed.
PEOPLE = re.compile(r"\b(?:other|different|seven|7) (?:people|persons?)\b|\bpeople's\b"
                    r"|\banother person's\b|\b(?:every|each|one) person's (?:demo|prompt|drawing|rendition)"
                    r"|\bcross-person\b|\bpeople per motion\b", re.I)

#: where prose about the demonstrations lives besides the docs: docstrings, comments, configs
SOURCES = sorted([*(ROOT / "p2a").rglob("*.py"), *(ROOT / "experiments").glob("*.py"),
                  *(ROOT / "conf").rglob("*.yaml"), *(ROOT / "examples").glob("*.py")])

#: a link target in markdown, and a file named in prose or a docstring
LINK = re.compile(r"\]\(([^)\s]+)\)")
NAMED = re.compile(r"(?<![\w/.])((?:docs/[\w.-]+\.(?:md|png|gif))|DESIGN\.md|uncertainty\.md)")


def _documented_keys() -> set[str]:
    keys = set()
    for row in re.findall(r"^\| (`[^|]+`) \|", DOCS["metrics.md"], re.M):
        keys |= set(re.findall(r"`([a-z_]+)`", row))
    return keys


def _dead_references(text: str, base: Path, links: bool = True) -> list[str]:
    """Markdown links (relative to ``base``; with ``links``) and named files (relative to the
    repo root or to ``base``) in ``text`` that are not in the checkout; web links and anchors
    are not checked."""
    dead = []
    for target in LINK.findall(text) if links else []:
        path = target.split("#")[0]
        if path and not re.match(r"[a-z]+:", path) and not (base / path).exists():
            dead.append(target)
    dead += [name for name in NAMED.findall(text)
             if not (ROOT / name).exists() and not (base / name).exists()]
    return dead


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
    planted = ("fixed in `3f2a9c1` (issue #12, stop 31), see /tmp/scratch.py; it used to stop "
               "early in the first version, and the threshold was changed")
    assert sum(bool(p.search(planted)) for p in HISTORY) == len(HISTORY)


#: where the data really is other people's: Omniglot's 20 drawers per character
BY_PEOPLE = ("people", "omniglot")


def _about_lasa(text: str) -> str:
    """``text`` without its paragraphs about Omniglot (drawn by 20 people per character)."""
    return "\n\n".join(p for p in text.split("\n\n") if "Omniglot" not in p)


def test_demonstrations_are_not_called_other_peoples():
    """LASA holds 7 demonstrations (repetitions) of each pattern and names no person; only
    Omniglot's pages, modules and paragraphs speak of other people."""
    found = [(name, m.group(0)) for name, text in [("README.md", README), *DOCS.items()]
             if Path(name).stem not in BY_PEOPLE for m in PEOPLE.finditer(_about_lasa(text))]
    found += [(str(p.relative_to(ROOT)), m.group(0)) for p in SOURCES if p.stem not in BY_PEOPLE
              for m in PEOPLE.finditer(_about_lasa(p.read_text()))]
    assert found == []


def test_the_people_pattern_catches_what_it_is_for_and_spares_the_operator():
    planted = ["fit on one person's demo, complete another person's demo of the shape",
               "30 shapes × 7 people", "every LASA case: other people's demos, moved",
               "the cross-person benchmark", "seven demonstrations by different people"]
    assert all(PEOPLE.search(s) for s in planted)
    kept = ["Learn only from what a person drew", "a person shows a motion once",
            "interactive backends for people", "only the person's left-mouse stroke is learned"]
    assert not any(PEOPLE.search(s) for s in kept)


def test_no_reference_to_a_file_that_is_not_in_the_repo():
    """Every relative link of the README and docs/ reaches a file, and no page, docstring or
    config cites a page that does not exist (such as a design note that was never added)."""
    dead = [(name, d) for name, text, base in [("README.md", README, ROOT),
                                               *((n, t, ROOT / "docs") for n, t in DOCS.items())]
            for d in _dead_references(text, base)]
    dead += [(str(p.relative_to(ROOT)), d) for p in SOURCES
             for d in _dead_references(p.read_text(), ROOT, links=p.suffix != ".py")]
    assert dead == []


def test_the_reference_check_catches_a_missing_file(tmp_path):
    planted = ("See [the notes](notes.md#speed) and [the guide](guide.md), DESIGN.md §2, "
               "docs/nowhere.md and [the site](https://example.org/x.md).")
    (tmp_path / "guide.md").write_text("")
    assert sorted(_dead_references(planted, tmp_path)) == ["DESIGN.md", "docs/nowhere.md",
                                                           "notes.md#speed"]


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
