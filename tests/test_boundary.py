"""The library boundary refuses what it cannot use, with a ValueError naming the problem."""

import warnings

import numpy as np
import pytest
import torch

from p2a.checkpoint import load, save
from p2a.validation import as_trajectory, positive


@pytest.mark.parametrize("bad, msg", [
    (np.zeros((4, 2), complex), "complex"),
    (torch.zeros(4, 2, dtype=torch.complex64), "complex"),
    ([[1 + 0j, 0.0], [1.0, 2.0]], "complex"),
    (np.zeros((4, 2), bool), "boolean"),
    (torch.zeros(4, 2, dtype=torch.bool), "boolean"),
    (np.array([[1.0, 2.0], [True, 3.0]], dtype=object), "bool"),
])
def test_complex_and_boolean_arrays_are_refused_not_cast(bad, msg):
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # no ComplexWarning on the way
        with pytest.raises(ValueError, match=msg):
            as_trajectory(bad, "prompt")


def test_real_arrays_still_pass():
    out = as_trajectory(np.arange(6, dtype=np.int32).reshape(3, 2))
    assert out.dtype == np.float64 and out.shape == (3, 2)


@pytest.mark.parametrize("bad", [True, 1j, np.bool_(True)])
def test_positive_refuses_bools_and_complex(bad):
    with pytest.raises(ValueError, match="positive number"):
        positive(bad, "scale")


def test_checkpoint_directory_gets_its_own_message(tmp_path):
    with pytest.raises(ValueError, match="is a directory"):
        load(tmp_path, "GeoGP")
    with pytest.raises(ValueError, match="does not exist"):
        load(tmp_path / "missing.pt", "GeoGP")


def test_checkpoint_cut_mid_write_is_refused(tmp_path):
    path = tmp_path / "skill.pt"
    save(path, "GeoGP", {"x": torch.arange(10_000, dtype=torch.float64)})
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])    # what a crash of a plain write leaves
    with pytest.raises(ValueError, match="corrupt"):
        load(path, "GeoGP")


def test_interrupted_atomic_save_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    path = tmp_path / "skill.pt"
    save(path, "GeoGP", {"x": torch.zeros(3)})
    before = path.read_bytes()

    def crash(obj, f, *a, **k):
        f.write(b"half a checkpoint")
        raise KeyboardInterrupt

    monkeypatch.setattr(torch, "save", crash)
    with pytest.raises(KeyboardInterrupt):
        save(path, "GeoGP", {"x": torch.ones(3)})
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["skill.pt"]


def test_written_files_get_the_mode_of_any_new_file_and_messages_print_plain_numbers(tmp_path):
    """A checkpoint or a metrics file is readable as any new file is (not private 0600, as
    the temporary file it is written through); a message says ``-1.0`` and ``1 sample``."""
    import os

    from p2a import GeoGP
    from p2a.atomic import atomic_open
    from p2a.datasets.demos import load_demo

    mask = os.umask(0o022)
    try:
        with atomic_open(tmp_path / "x.json") as fh:
            fh.write(b"{}")
        GeoGP().fit(load_demo("s")).save(tmp_path / "s.pt")
    finally:
        os.umask(mask)
    for name in ("x.json", "s.pt"):
        assert (tmp_path / name).stat().st_mode & 0o777 == 0o644
    with pytest.raises(ValueError, match=r"got -1.0$"):
        positive(np.float64(-1.0), "scale")
    with pytest.raises(ValueError, match="has 1 sample, at least 2"):
        as_trajectory([[0.0, 1.0]], "prompt", min_len=2)
