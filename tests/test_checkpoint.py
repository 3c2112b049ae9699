import re

import numpy as np
import pytest
import torch

from p2a import GeoGP, Similarity, SkillLibrary


@pytest.fixture(scope="module")
def trained(demos):
    return GeoGP(preset="default", train={"iterations": 10}).fit(demos["alpha"])


def test_geogp_round_trip_identical(trained, demos, tmp_path):
    path = tmp_path / "alpha.pt"
    trained.save(path)
    back = GeoGP.load(path)
    prompt = Similarity(2.0, 1.0, np.zeros(2)).apply(demos["alpha"][:70])
    a, b = trained.predict(prompt), back.predict(prompt)
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.std, b.std)
    assert back.config == trained.config
    raw = torch.load(path, weights_only=True)
    assert raw["format"] == "p2a" and raw["kind"] == "GeoGP" and raw["version"] == 1
    assert not list(tmp_path.glob(".*tmp"))  # no temp file left behind


def test_library_round_trip(demos, tmp_path):
    lib = SkillLibrary()
    lib.add("alpha", demos["alpha"])
    lib.add("s", demos["s"])
    lib.save(tmp_path / "lib.pt")
    back = SkillLibrary.load(tmp_path / "lib.pt")
    prompt = 0.5 * demos["s"][:90]
    assert back.names == lib.names
    assert back.classify(prompt) == lib.classify(prompt)
    assert np.array_equal(back.complete(prompt)[1].positions, lib.complete(prompt)[1].positions)


def test_settings_saved_as_none_come_back_as_none(demos, tmp_path):
    """A paper-preset skill (no stop recovery, no phase test, no guard, no denoising) and a
    library of them load with those settings off, not with the default's, and predict the
    same; a stored setting this version does not know is a clear error."""
    model = GeoGP("paper").fit(demos["alpha"])
    model.save(tmp_path / "paper.pt")
    back = GeoGP.load(tmp_path / "paper.pt")
    assert back.config == model.config
    assert back.config.stop_recover is None and back.config.extrapolation_guard is None
    prompt = Similarity(1.4, -0.6, np.array([0.2, 0.1])).apply(demos["alpha"][:70])
    assert np.array_equal(back.predict(prompt).positions, model.predict(prompt).positions)
    lib = SkillLibrary(model="paper")
    lib.add("alpha", demos["alpha"])
    lib.save(tmp_path / "lib.pt")
    again = SkillLibrary.load(tmp_path / "lib.pt")
    assert again.model_config == lib.model_config and again["alpha"].config == model.config
    state = model.state()
    state["config"]["no_such_setting"] = 1
    with pytest.raises(ValueError, match="no_such_setting"):
        GeoGP.from_state(state)


def test_bad_files_raise_value_error(trained, tmp_path):
    empty = tmp_path / "empty.pt"
    empty.write_bytes(b"")
    corrupt = tmp_path / "corrupt.pt"
    corrupt.write_bytes(b"\x80\x04 definitely not a checkpoint")
    foreign = tmp_path / "foreign.pt"
    torch.save({"weights": torch.zeros(3)}, foreign)
    newer = tmp_path / "newer.pt"
    torch.save({"format": "p2a", "kind": "GeoGP", "version": 99, "state": {}}, newer)
    lib = tmp_path / "lib.pt"
    SkillLibrary().save(lib)
    for path, msg in [(empty, "empty"), (corrupt, "corrupt"), (foreign, "not a p2a"),
                      (newer, "version 99"), (lib, "SkillLibrary"),
                      (tmp_path / "missing.pt", "does not exist")]:
        with pytest.raises(ValueError, match=msg):
            GeoGP.load(path)
    broken = tmp_path / "broken.pt"
    torch.save({"format": "p2a", "kind": "GeoGP", "version": 1, "state": {"config": {}}}, broken)
    with pytest.raises(ValueError, match="no valid GeoGP"):
        GeoGP.load(broken)


@pytest.mark.parametrize("name, write, says", [
    ("notes.txt", lambda f: f.write_text("x,y\n0.0,0.1\n"),
     r"it is a text file, not a torch file \(it begins 'x,y'\)"),
    ("empty.pt", lambda f: f.write_bytes(b""), "the file is empty"),
    ("random.pt", lambda f: f.write_bytes(bytes(range(1, 200)) + b"\x00\xff"),
     "it is not a torch file"),
    ("array.npy", lambda f: np.save(f, np.zeros(3)), "it is a NumPy .npy file, not a torch file"),
    ("tensor.pt", lambda f: torch.save(torch.zeros(3), f),
     "it is a torch file of another kind, holding a Tensor"),
    ("weights.pt", lambda f: torch.save({"weights": torch.zeros(3)}, f),
     "it is a torch file of another kind, a dict with keys 'weights'"),
    ("module.pt", lambda f: torch.save(torch.nn.Linear(2, 2), f),
     "it is a torch file of another kind: it holds objects other than tensors"),
])
def test_a_file_that_is_not_a_checkpoint_is_named_and_said_what_it_is(tmp_path, name, write, says):
    path = tmp_path / name
    write(path)
    with pytest.raises(ValueError) as err:
        GeoGP.load(path)
    msg = str(err.value)
    assert msg.startswith(f"{path} is not a p2a checkpoint: "), msg
    assert re.search(says, msg), msg
    assert "Error" not in msg  # no raw exception type name


def test_a_truncated_checkpoint_is_called_truncated(trained, tmp_path):
    path = tmp_path / "cut.pt"
    trained.save(path)
    data = path.read_bytes()
    for cut in (len(data) // 2, len(data) - 10):
        path.write_bytes(data[:cut])
        with pytest.raises(ValueError, match=re.escape(f"{path} is not a p2a checkpoint: it is a "
                                                       "truncated or corrupt torch file")):
            GeoGP.load(path)


def test_a_zip_archive_is_not_a_torch_file(tmp_path):
    import zipfile
    path = tmp_path / "bundle.pt"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("readme.txt", "hello")
    with pytest.raises(ValueError, match="it is a zip archive, not a torch file"):
        SkillLibrary.load(path)


def test_failed_save_keeps_the_old_file(trained, tmp_path, monkeypatch):
    path = tmp_path / "model.pt"
    trained.save(path)
    before = path.read_bytes()

    def boom(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(torch, "save", boom)
    with pytest.raises(OSError):
        trained.save(path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.pt"]


def test_unsaveable_config_and_unfitted(tmp_path):
    import gpytorch
    with pytest.raises(ValueError, match="not fitted"):
        GeoGP().save(tmp_path / "x.pt")
    m = GeoGP(kernel=gpytorch.kernels.RBFKernel())
    m.fit(np.c_[np.linspace(0, 1, 40), np.sin(np.linspace(0, 3, 40))])
    with pytest.raises(ValueError, match="config node"):
        m.save(tmp_path / "x.pt")
    assert not (tmp_path / "x.pt").exists()
    with pytest.raises(ValueError, match="does not exist"):
        GeoGP().fit(m.demo).save(tmp_path / "no" / "x.pt")


def _same_prediction(a, b):
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.std, b.std)
    assert np.array_equal(a.tube(0.9), b.tube(0.9)) and a.stop_reason == b.stop_reason
    assert a.info.keys() == b.info.keys()
    for key, value in a.info.items():
        other = b.info[key]
        assert (np.array_equal(value, other) if isinstance(value, np.ndarray) else value == other), key


def test_loaded_models_predict_bit_for_bit_without_retraining(demos, tmp_path, monkeypatch):
    """One rendition, three renditions and a library of both, saved and loaded: every
    prediction is the saved model's exactly, and loading restores the GPs, training none."""
    import inspect

    from p2a.gp.model_set import GPModelSet

    s, alpha = demos["s"], demos["alpha"]
    warped = s + 0.004 * np.sin(np.linspace(0, 3 * np.pi, len(s)))[:, None]
    renditions = [s, Similarity(0.7, 0.4, [0.2, -0.1]).apply(warped[::2]), 1.3 * s[3:]]
    one = GeoGP(train={"iterations": 10}).fit(alpha)
    three = GeoGP(train={"iterations": 10}).fit(renditions)
    lib = SkillLibrary()
    lib.add("alpha", alpha)
    lib.add("s", renditions)
    one.save(tmp_path / "one.pt")
    three.save(tmp_path / "three.pt")
    lib.save(tmp_path / "lib.pt")

    def no_training(*args, **kwargs):
        raise AssertionError("a checkpoint's GP was retrained")

    monkeypatch.setattr(GPModelSet, "_train", no_training)
    monkeypatch.setattr(GPModelSet, "_initialise", no_training)
    one_back, three_back = GeoGP.load(tmp_path / "one.pt"), GeoGP.load(tmp_path / "three.pt")
    lib_back = SkillLibrary.load(tmp_path / "lib.pt")
    assert len(one_back.renditions) == 1 and len(three_back.renditions) == 3
    prompts = [Similarity(1.4, -0.6, [0.3, 0.1]).apply(s[:80]),
               Similarity(2.0, 1.0, np.zeros(2)).apply(alpha[:70]), s[:20]]
    for prompt in prompts:
        _same_prediction(one.predict(prompt), one_back.predict(prompt))
        _same_prediction(three.predict(prompt), three_back.predict(prompt))
        assert lib_back.classify(prompt) == lib.classify(prompt)
        _same_prediction(lib.complete(prompt)[1], lib_back.complete(prompt)[1])
    assert list(inspect.signature(GeoGP.fit).parameters) == ["self", "demo"]   # no restore arguments
