"""Every file loader refuses a pickle payload: loading raises ValueError and runs nothing.

One helper (:func:`assert_refuses_pickle`) takes a genuine file, plants an object whose
unpickling would run code at one place of its payload, and loads it. Every loader is listed
in :data:`LOADERS`; a source scan makes sure that a new ``torch.load`` (or any other
unpickling call) in p2a or the apps is one of them.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import numpy as np
import pytest
import torch

from p2a import GeoGP, SkillLibrary
from p2a.gui.session import Session, load_session, save_session

ROOT = Path(__file__).resolve().parents[1]


class RunsCode:
    """Unpickled, it runs ``exec`` on a line that writes ``marker``: what a hostile file does."""

    def __init__(self, marker: Path):
        self.marker = marker

    def __reduce__(self):
        return exec, (f"import pathlib; pathlib.Path({str(self.marker)!r}).write_text('ran')",)


def _plant(payload, where: tuple, value):
    node = payload
    for key in where[:-1]:
        node = node[key]
    node[where[-1]] = value
    return payload


def assert_refuses_pickle(load, genuine: Path, where: tuple, tmp_path: Path) -> None:
    """``genuine``'s payload with a code-running object at ``where`` (keys and indices into
    it): ``load`` of that file raises ValueError, and the code did not run."""
    marker = tmp_path / "code-ran"
    payload = torch.load(genuine, weights_only=True)
    _plant(payload, where, RunsCode(marker))
    hostile = tmp_path / f"hostile-{genuine.name}"
    torch.save(payload, hostile)
    with pytest.raises(ValueError):
        load(hostile)
    assert not marker.exists(), f"{load.__qualname__} ran code from {hostile.name}"
    torch.load(hostile, weights_only=False)      # the file is live: plain unpickling runs it
    assert marker.read_text() == "ran"


def _demo():
    t = np.linspace(0.0, 3.0, 60)
    return np.c_[t, np.sin(t)] * 0.05


def _model_file(d: Path) -> Path:
    GeoGP().fit(_demo()).save(d / "model.pt")
    return d / "model.pt"


def _library(open_set=None) -> SkillLibrary:
    lib = SkillLibrary(open_set=open_set)
    lib.add("wave", _demo())
    return lib


def _library_file(d: Path) -> Path:
    _library(open_set="default").save(d / "library.pt")
    return d / "library.pt"


def _session_file(d: Path) -> Path:
    lib = _library(open_set="default")
    save_session(d / "session.pt", Session({"wave": _demo()}, lib, _demo()[:20], "wave"))
    return d / "session.pt"


# (name, loader, writes a genuine file, where the hostile object goes in its payload)
LOADERS = [
    ("GeoGP.load: the demo", GeoGP.load, _model_file, ("state", "demo")),
    ("GeoGP.load: the GP state", GeoGP.load, _model_file, ("state", "gp")),
    ("GeoGP.load: the whole state", GeoGP.load, _model_file, ("state",)),
    ("SkillLibrary.load: a skill", SkillLibrary.load, _library_file, ("state", "skills", 0)),
    ("SkillLibrary.load: the open-set rule", SkillLibrary.load, _library_file,
     ("state", "config", "open_set")),
    ("SkillLibrary.load: the index", SkillLibrary.load, _library_file,
     ("state", "index", "signatures")),
    ("load_session: a demo", load_session, _session_file, ("demos", "wave")),
    ("load_session: the prompt", load_session, _session_file, ("prompt",)),
    ("load_session: the library's open-set rule", load_session, _session_file,
     ("library", "config", "open_set")),
    ("load_session: the library's index", load_session, _session_file,
     ("library", "index", "signatures")),
]


@pytest.mark.parametrize("name, load, write, where", LOADERS, ids=[row[0] for row in LOADERS])
def test_loader_refuses_a_pickle_payload(name, load, write, where, tmp_path):
    genuine = write(tmp_path)
    load(genuine)                      # the untouched file loads
    assert_refuses_pickle(load, genuine, where, tmp_path)


# The functions that unpickle files, each tested above through the public loaders.
GUARDED = {("p2a/checkpoint.py", "load"), ("p2a/gui/session.py", "load_session")}
UNPICKLING = re.compile(r"\btorch\.load\(|\bpickle\.loads?\(|\bjoblib\.load\(|allow_pickle\s*=\s*True"
                        r"|\bdill\.loads?\(|\bcloudpickle\.loads?\(")


def _unpickling_sites() -> set[tuple[str, str]]:
    sites = set()
    for folder in ("p2a", "experiments"):
        for path in sorted((ROOT / folder).rglob("*.py")):
            text = path.read_text()
            if not UNPICKLING.search(text):
                continue
            tree = ast.parse(text)
            for fn in ast.walk(tree):
                if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    body = ast.get_source_segment(text, fn) or ""
                    # a call, not a mention in a docstring
                    calls = [n for n in ast.walk(fn) if isinstance(n, ast.Call)
                             and UNPICKLING.search(ast.get_source_segment(text, n) or "")]
                    if calls and body:
                        sites.add((path.relative_to(ROOT).as_posix(), fn.name))
            module_calls = [n for n in tree.body if not isinstance(
                n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef))
                and UNPICKLING.search(ast.get_source_segment(text, n) or "")
                and any(isinstance(c, ast.Call) for c in ast.walk(n))]
            if module_calls:
                sites.add((path.relative_to(ROOT).as_posix(), "<module>"))
    return sites


def test_every_unpickling_call_is_a_tested_loader():
    """A new ``torch.load`` (or pickle) call is a new loader: give it a row in LOADERS and
    add its function to GUARDED."""
    assert _unpickling_sites() == GUARDED
