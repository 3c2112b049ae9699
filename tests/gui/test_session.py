"""Session files: one torch file, weights_only-loadable, atomic, and clear errors."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from p2a import SkillLibrary
from p2a.gui.session import FORMAT, VERSION, Session, load_session, save_session


@pytest.fixture(scope="module")
def library(alpha):
    lib = SkillLibrary()
    lib.add("alpha", alpha)
    return lib


def test_round_trip_weights_only(tmp_path, library, alpha):
    f = tmp_path / "s.pt"
    prompt = alpha[:30] * 0.5
    ses = Session({"alpha": alpha}, library, prompt, "alpha", {"pen_speed": 0.04})
    save_session(f, ses)
    raw = torch.load(f, weights_only=True)  # no pickled objects inside
    assert raw["format"] == FORMAT and raw["version"] == VERSION
    assert isinstance(raw["demos"]["alpha"], torch.Tensor)
    back = load_session(f)
    assert back.library.names == ["alpha"] and back.current == "alpha"
    np.testing.assert_array_equal(back.demos["alpha"], alpha)
    np.testing.assert_array_equal(back.prompt, prompt)
    assert back.meta == {"pen_speed": 0.04}
    a = library.complete(prompt)[1].positions
    b = back.library.complete(prompt)[1].positions
    np.testing.assert_allclose(a, b, atol=1e-12)
    assert [p.name for p in tmp_path.iterdir()] == ["s.pt"]  # no temp file left


def test_failed_write_keeps_old_file(tmp_path, library, alpha, monkeypatch):
    f = tmp_path / "s.pt"
    save_session(f, Session({"alpha": alpha}, library))
    old = f.read_bytes()

    def broken(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(torch, "save", broken)
    with pytest.raises(OSError, match="disk full"):
        save_session(f, Session({}, None))
    assert f.read_bytes() == old
    assert [p.name for p in tmp_path.iterdir()] == ["s.pt"]


@pytest.mark.parametrize(
    "payload, match",
    [
        ({"x": 1}, "not a p2a GUI session"),
        ([1, 2, 3], "not a p2a GUI session"),
        ({"format": FORMAT, "version": 99}, "unsupported session version"),
        ({"format": FORMAT, "version": VERSION, "demos": 3}, "no demos"),
        ({"format": FORMAT, "version": VERSION, "demos": {"a": torch.zeros(3)}}, "demo 'a'"),
        ({"format": FORMAT, "version": VERSION, "demos": {"a": [[0, 0]]}}, "not a tensor"),
        (
            {"format": FORMAT, "version": VERSION, "demos": {}, "prompt": torch.full((3, 2), float("nan"))},
            "prompt",
        ),
        (
            {"format": FORMAT, "version": VERSION, "demos": {}, "library": {"junk": 1}},
            "bad skill library",
        ),
    ],
)
def test_bad_payloads(tmp_path, payload, match):
    f = tmp_path / "bad.pt"
    torch.save(payload, f)
    with pytest.raises(ValueError, match=match):
        load_session(f)


@pytest.mark.parametrize("content", [b"", b"garbage", b"PK\x03\x04broken zip"])
def test_unreadable_files(tmp_path, content):
    f = tmp_path / "bad.pt"
    f.write_bytes(content)
    with pytest.raises(ValueError, match="not a readable session file"):
        load_session(f)


class Evil:
    pass


def test_pickled_object_is_refused(tmp_path):
    f = tmp_path / "evil.pt"
    torch.save({"format": FORMAT, "version": VERSION, "demos": {}, "x": Evil()}, f)
    with pytest.raises(ValueError, match="pickled Python objects, which are refused"):
        load_session(f)


def test_missing_file(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        load_session(tmp_path / "nope.pt")


def test_renditions_round_trip_and_one_rendition_files_still_load(tmp_path, alpha):
    lib = SkillLibrary()
    lib.add("alpha", alpha)
    one = tmp_path / "one.pt"
    save_session(one, Session({"alpha": alpha}, lib, None, "alpha"))
    # a one-rendition skill is stored as sessions always stored it: no renditions key
    assert "renditions" not in torch.load(one, weights_only=True)["library"]["skills"][0]
    lib.learn("alpha", 0.9 * alpha[::2] + 0.01)
    two = tmp_path / "two.pt"
    save_session(two, Session({"alpha": alpha}, lib, None, "alpha"))
    assert load_session(one).library.renditions("alpha") == 1
    back = load_session(two).library
    assert back.renditions("alpha") == 2
    for a, b in zip(back["alpha"].renditions, lib["alpha"].renditions, strict=True):
        np.testing.assert_array_equal(a, b)
