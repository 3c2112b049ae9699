"""Tests for p2a.datasets.demos: file round trips, resampling, bundled demos, bad input."""

from __future__ import annotations

import re

import numpy as np
import pytest
import torch

from p2a.datasets import demos as data
from p2a.datasets.demos import (
    BOARD_SIZE,
    DEFAULT_DT,
    demo_names,
    load_demo,
    load_trajectory,
    resample,
    save_trajectory,
)

EXPECTED_DEMOS = {"treble_clef", "alpha", "s", "spiral", "figure_eight", "heart"}


def _wiggle(n=37, seed=0, dim=2):
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.normal(scale=0.003, size=(n, dim)), axis=0)


# --------------------------------------------------------------------------- round trips


@pytest.mark.parametrize("suffix", [".csv", ".npy"])
def test_round_trip_exact_with_times(tmp_path, suffix):
    pos = _wiggle()
    f = tmp_path / f"traj{suffix}"
    save_trajectory(f, pos, dt=0.1)
    back, t = load_trajectory(f, return_times=True)
    assert back.dtype == np.float64 and back.shape == pos.shape
    np.testing.assert_array_equal(back, pos)
    np.testing.assert_allclose(t, 0.1 * np.arange(len(pos)))


@pytest.mark.parametrize("suffix", [".csv", ".npy"])
def test_round_trip_exact_in_3d(tmp_path, suffix):
    pos = _wiggle(dim=3)
    f = tmp_path / f"traj{suffix}"
    save_trajectory(f, pos, dt=0.1)
    back, t = load_trajectory(f, return_times=True)
    assert back.dtype == np.float64 and back.shape == pos.shape == (37, 3)
    np.testing.assert_array_equal(back, pos)
    np.testing.assert_allclose(t, 0.1 * np.arange(len(pos)))
    if suffix == ".csv":
        assert f.read_text().splitlines()[0] == "t,x,y,z"
    else:
        assert np.load(f).shape == (37, 4)


def test_four_column_csv_is_read_as_3d(tmp_path):
    f = tmp_path / "reach.csv"
    f.write_text("T, X, Y, Z\n0,0,0,0\n0.05,0.01,0.02,0.03\n\n0.1,0.02,0.04,0.06\n")
    pos, t = load_trajectory(f, return_times=True)
    np.testing.assert_array_equal(pos, [[0, 0, 0], [0.01, 0.02, 0.03], [0.02, 0.04, 0.06]])
    np.testing.assert_array_equal(t, [0.0, 0.05, 0.1])
    g = tmp_path / "xyz.csv"
    g.write_text("x,y,z\n0,0,0\n1,2,3\n")
    back, none = load_trajectory(g, return_times=True)
    assert back.shape == (2, 3) and none is None


@pytest.mark.parametrize("header", ["t,x,z", "t,x,y,w", "t,x,y,z,w", "t,y,x", "x", "t,x,y,"])
def test_unknown_header_is_refused_naming_the_file(tmp_path, header):
    f = tmp_path / "odd.csv"
    n = len(header.split(","))
    f.write_text(header + "\n" + ",".join(["0"] * n) + "\n" + ",".join(["1"] * n) + "\n")
    with pytest.raises(ValueError, match=rf"^{re.escape(str(f))}: header must be 't,x,y' or "
                                         rf"'t,x,y,z'.*got {re.escape(repr(header))}$"):
        load_trajectory(f)


@pytest.mark.parametrize(
    "content, match",
    [
        ("t,x,y,z\n0,1,2,3\n0.05,1,2\n", "odd.csv:3: expected 4 values, got 3"),
        ("t,x,y,z\n0,1,2,3\n0.05,1,2,oops\n", "odd.csv:3: not a number"),
        ("t,x,y,z\n0,1,2,3\n0,1,2,4\n", "odd.csv: times must be strictly increasing"),
        ("t,x,y,z\n0,1,2,3\n", "odd.csv has 1 sample, at least 2"),
        ("x,y,z\n0,1,2\n1,2,inf\n", "odd.csv contains NaN or inf"),
    ],
)
def test_bad_3d_files_name_the_file_and_the_problem(tmp_path, content, match):
    f = tmp_path / "odd.csv"
    f.write_text(content)
    with pytest.raises(ValueError, match=re.escape(match)):
        load_trajectory(f)


def test_csv_header_and_decimals(tmp_path):
    f = tmp_path / "a.csv"
    save_trajectory(f, [[0.1234567, 0.0], [0.2, 0.3]], decimals=3)
    lines = f.read_text().splitlines()
    assert lines[0] == "t,x,y"
    assert lines[1] == "0.000,0.123,0.000"
    np.testing.assert_allclose(load_trajectory(f), [[0.123, 0.0], [0.2, 0.3]])


def test_save_is_atomic_and_leaves_no_temp(tmp_path):
    f = tmp_path / "sub" / "a.csv"
    save_trajectory(f, _wiggle())
    save_trajectory(f, _wiggle(5))  # overwrite in place
    assert len(load_trajectory(f)) == 5
    assert sorted(p.name for p in f.parent.iterdir()) == ["a.csv"]


def test_failed_save_keeps_old_file(tmp_path):
    f = tmp_path / "a.csv"
    save_trajectory(f, _wiggle(4))
    with pytest.raises(ValueError, match="NaN"):
        save_trajectory(f, [[0.0, 0.0], [np.nan, 1.0]])
    assert len(load_trajectory(f)) == 4
    assert [p.name for p in tmp_path.iterdir()] == ["a.csv"]


def test_load_xy_csv_and_npy_two_columns(tmp_path):
    f = tmp_path / "xy.csv"
    f.write_text("x, y\n0,0\n1,2\n\n3,4\n")
    np.testing.assert_array_equal(load_trajectory(f), [[0, 0], [1, 2], [3, 4]])
    assert load_trajectory(f, return_times=True)[1] is None
    g = tmp_path / "xy.npy"
    np.save(g, np.array([[0.0, 1.0], [2.0, 3.0]]))
    np.testing.assert_array_equal(load_trajectory(g), [[0, 1], [2, 3]])


# --------------------------------------------------------------------------- resample


def test_resample_times_interpolates_at_known_times():
    t = np.array([0.0, 0.1, 0.4, 0.5])
    x = np.array([[0.0, 0.0], [1.0, 2.0], [4.0, -1.0], [5.0, 0.0]])
    out = resample(x, times=t, dt=0.05)
    assert out.shape == (11, 2)
    np.testing.assert_allclose(out[0], [0, 0])
    np.testing.assert_allclose(out[1], [0.5, 1.0])  # t = 0.05, halfway in the first segment
    np.testing.assert_allclose(out[4], [2.0, 1.0])  # t = 0.2, a third into the second segment
    np.testing.assert_allclose(out[-1], [5.0, 0.0])


def test_resample_times_offset_start_and_truncated_end():
    t = np.array([2.0, 2.12])
    out = resample([[0.0, 0.0], [1.2, 0.0]], times=t, dt=0.05)
    np.testing.assert_allclose(out[:, 0], [0.0, 0.5, 1.0])  # 2.0, 2.05, 2.10; 2.12 not a sample


def test_resample_pen_speed_spacing_and_end_point():
    poly = np.array([[0.0, 0.0], [0.03, 0.0], [0.03, 0.0], [0.03, 0.0415], [0.0, 0.06]])
    out = resample(poly, pen_speed=0.04, dt=0.05)
    steps = np.linalg.norm(np.diff(out, axis=0), axis=1)
    # equal arc-length steps; chords only shorten across the corners
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(poly, axis=0), axis=1))])
    n_full = int(arc[-1] // 0.002)
    assert len(out) == n_full + 2  # samples 0..n_full plus the kept end point
    straight = steps[:14]  # first 15 samples lie on the first segment
    np.testing.assert_allclose(straight, 0.002, rtol=1e-9)
    assert np.all(steps <= 0.002 + 1e-12)
    np.testing.assert_allclose(out[0], poly[0])
    np.testing.assert_allclose(out[-1], poly[-1])


def test_resample_pen_speed_exact_multiple_has_no_duplicate_end():
    out = resample([[0.0, 0.0], [0.01, 0.0]], pen_speed=0.02, dt=0.05)  # step 1 mm
    assert out.shape == (11, 2)
    np.testing.assert_allclose(np.diff(out[:, 0]), 0.001)


def test_resample_short_polyline_keeps_both_ends():
    out = resample([[0.0, 0.0], [1e-4, 0.0]], pen_speed=0.04)
    np.testing.assert_allclose(out, [[0.0, 0.0], [1e-4, 0.0]])


def test_resample_accepts_torch():
    out = resample(torch.tensor([[0.0, 0.0], [1.0, 0.0]]), times=torch.tensor([0.0, 1.0]), dt=0.5)
    np.testing.assert_allclose(out[:, 0], [0.0, 0.5, 1.0])


# --------------------------------------------------------------------------- demos


def test_demo_names():
    assert set(demo_names()) >= EXPECTED_DEMOS
    assert data.DEMO_DIR.name == "demos" and data.DEMO_DIR.is_dir()


@pytest.mark.parametrize("name", sorted(EXPECTED_DEMOS))
def test_demo_is_plausible(name):
    demo = load_demo(name)
    assert demo.dtype == np.float64 and demo.ndim == 2 and demo.shape[1] == 2
    assert 150 <= len(demo) <= 400
    assert np.all(np.isfinite(demo))
    assert np.all(np.abs(demo) <= BOARD_SIZE / 2)
    speed = np.linalg.norm(np.diff(demo, axis=0), axis=1) / DEFAULT_DT
    assert speed[0] > 0.01  # moving from the first sample
    assert 0.01 < speed.min() and speed.max() < 0.07
    assert speed.std() > 0.003  # not constant speed
    # the start does not retrace itself: the first 10 samples are all distinct
    first = demo[:10]
    gaps = np.linalg.norm(first[:, None] - first[None], axis=-1) + np.eye(10)
    assert gaps.min() > 1e-4
    # the end is not the start
    assert np.linalg.norm(demo[-1] - demo[0]) > 0.005


def test_demo_csvs_match_generator():
    """The committed CSVs are what data/make_demos.py produces."""
    import importlib.util

    script = data.DEMO_DIR.parent / "make_demos.py"
    spec = importlib.util.spec_from_file_location("make_demos", script)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    made = mod.make_all()
    for name, traj in made.items():
        np.testing.assert_allclose(load_demo(name), traj, atol=1e-6)


# --------------------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    "points, match",
    [
        (np.zeros((5, 4)), "shape"),
        (np.zeros(5), "shape"),
        (np.zeros((1, 2)), "at least 2"),
        ([[0.0, 0.0], [np.nan, 1.0]], "NaN"),
        ([[0.0, 0.0], [np.inf, 1.0]], "inf"),
        ([["a", "b"], ["c", "d"]], "numeric"),
    ],
)
def test_bad_points(points, match):
    with pytest.raises(ValueError, match=match):
        resample(points, pen_speed=0.04)
    with pytest.raises(ValueError, match=match):
        save_trajectory("/tmp/never-written.csv", points)


def test_resample_takes_planar_or_spatial_points_only():
    assert resample(np.cumsum(np.ones((5, 3)), axis=0), pen_speed=1.0, dt=0.5).shape[1] == 3
    with pytest.raises(ValueError, match=r"shape \(T, 2\) or \(T, 3\), got \(5, 4\)"):
        resample(np.zeros((5, 4)), pen_speed=0.04)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(), "exactly one"),
        (dict(times=[0.0, 1.0, 2.0], pen_speed=0.04), "exactly one"),
        (dict(times=[0.0, 1.0, 1.0]), "strictly increasing"),
        (dict(times=[0.0, 2.0, 1.0]), "strictly increasing"),
        (dict(times=[0.0, 1.0]), r"shape \(3,\)"),
        (dict(times=[0.0, np.nan, 2.0]), "NaN"),
        (dict(times=[0.0, 1.0, 2.0], dt=0.0), "dt"),
        (dict(times=[0.0, 1.0, 2.0], dt=-0.05), "dt"),
        (dict(pen_speed=0.0), "pen_speed"),
        (dict(pen_speed=-1.0), "pen_speed"),
        (dict(pen_speed="fast"), "pen_speed"),
        (dict(times=[0.0, 0.01, 0.02]), "shorter than dt"),
    ],
)
def test_bad_resample_args(kwargs, match):
    pts = [[0.0, 0.0], [0.01, 0.0], [0.02, 0.01]]
    with pytest.raises(ValueError, match=match):
        resample(pts, **kwargs)


def test_resample_not_moving():
    with pytest.raises(ValueError, match="do not move"):
        resample([[0.1, 0.1], [0.1, 0.1], [0.1, 0.1]], pen_speed=0.04)


def test_save_bad_dt(tmp_path):
    with pytest.raises(ValueError, match="dt"):
        save_trajectory(tmp_path / "a.csv", _wiggle(), dt=0)
    assert not list(tmp_path.iterdir())


def test_unknown_demo_lists_known():
    with pytest.raises(ValueError, match="unknown demo 'nope'.*treble_clef"):
        load_demo("nope")


@pytest.mark.parametrize(
    "name, content, match",
    [
        ("bad_header.csv", "a,b\n1,2\n3,4\n", "header"),
        ("short_row.csv", "t,x,y\n0,1,2\n0.05,1\n", "expected 3 values"),
        ("text.csv", "t,x,y\n0,1,2\n0.05,oops,1\n", "not a number"),
        ("nan.csv", "t,x,y\n0,1,2\n0.05,nan,1\n", "NaN"),
        ("one.csv", "t,x,y\n0,1,2\n", "at least 2"),
        ("empty.csv", "", "header"),
        ("times.csv", "t,x,y\n0,1,2\n0,1,3\n", "strictly increasing"),
        ("binary.csv", b"\xff\xfe\x00garbage", "cannot read"),
        ("junk.npy", b"not a numpy file", "cannot read"),
    ],
)
def test_bad_files(tmp_path, name, content, match):
    f = tmp_path / name
    if isinstance(content, bytes):
        f.write_bytes(content)
    else:
        f.write_text(content)
    with pytest.raises(ValueError, match=match):
        load_trajectory(f)


def test_bad_npy_shapes(tmp_path):
    for arr in (np.zeros((4, 5)), np.zeros((4, 1)), np.zeros(4), np.zeros((2, 2, 2))):
        f = tmp_path / "a.npy"
        np.save(f, arr)
        with pytest.raises(ValueError, match=r"a\.npy: array must have shape \(T, 2\) \[x, y\], "
                                             r"\(T, 3\) \[t, x, y\] or \(T, 4\) \[t, x, y, z\]"):
            load_trajectory(f)
    for arr in ([[0.0, 1.0, 2.0], [0.0, 1.0, 2.0]], np.zeros((4, 4))):  # a t column, not increasing
        np.save(f, np.array(arr))
        with pytest.raises(ValueError, match="strictly increasing"):
            load_trajectory(f)


def test_missing_file(tmp_path):
    with pytest.raises(ValueError, match="no such file"):
        load_trajectory(tmp_path / "missing.csv")


def test_missing_demo_dir(monkeypatch, tmp_path):
    monkeypatch.setattr(data, "DEMO_DIR", tmp_path / "nowhere")
    with pytest.raises(FileNotFoundError, match="bundled demos not found"):
        demo_names()
