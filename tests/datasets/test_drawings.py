"""p2a.datasets.drawings: drawing CSVs (t,x,y[,z],stroke) read at the model's rate, pen-up
gaps from the timestamps, dots kept, trajectory files as one stroke, exact round trips and
one-line errors naming the file and the problem."""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest

from p2a.datasets.demos import TimestampWarning, save_trajectory
from p2a.datasets.drawings import load_drawing, save_drawing
from p2a.drawing import Drawing


def _write(path, text):
    path.write_text(text)
    return path


def _drawing(dim: int) -> Drawing:
    """A loop, a dot (one sample), a tick (two samples) and a wave, at 20 Hz, in metres."""
    s = np.linspace(0.0, 2 * np.pi, 40)
    loop = np.c_[0.03 * np.cos(s), 0.02 * np.sin(s)]
    dot = np.array([[0.041, 0.037]])
    tick = np.array([[0.05, 0.0], [0.0512, 0.0031]])
    wave = np.c_[np.linspace(0.06, 0.14, 33), 0.01 * np.sin(np.linspace(0, 7, 33))]
    strokes = [loop, dot, tick, wave]
    if dim == 3:
        strokes = [np.c_[p, 0.002 * np.arange(len(p)) + 0.1 * k] for k, p in enumerate(strokes)]
    return Drawing(strokes, gaps=[0.35, 1.2, 0.0])


# --------------------------------------------------------------------------- round trips


@pytest.mark.parametrize("dim", [2, 3])
def test_save_then_load_gives_the_drawing_back_exactly(tmp_path, dim):
    d = _drawing(dim)
    f = tmp_path / "d.csv"
    save_drawing(f, d)
    with warnings.catch_warnings():
        warnings.simplefilter("error")                  # a clean file loads without a note
        back = load_drawing(f)
    assert back == d
    assert [len(s) for s in back.strokes] == [40, 1, 2, 33]
    header = f.read_text().splitlines()[0]
    assert header == ("t,x,y,stroke" if dim == 2 else "t,x,y,z,stroke")


def test_saved_times_keep_the_gaps_and_a_missing_gap_is_one_period(tmp_path):
    bar = np.c_[np.linspace(0, 1, 3), np.zeros(3)]
    f = tmp_path / "d.csv"
    save_drawing(f, Drawing([bar, bar + 1, bar + 2], gaps=[0.4, None]), dt=0.1)
    rows = [line.split(",") for line in f.read_text().splitlines()[1:]]
    assert [r[0] for r in rows] == ["0.0", "0.1", "0.2", "0.6", "0.7", "0.8", "0.9", "1.0", "1.1"]
    assert [r[-1] for r in rows] == ["0"] * 3 + ["1"] * 3 + ["2"] * 3
    assert load_drawing(f, rate=10).gaps == (0.4, 0.1)


def test_a_single_array_is_saved_as_one_stroke(tmp_path):
    f = tmp_path / "one.csv"
    line = np.c_[np.linspace(0, 1, 5), np.zeros(5)]
    save_drawing(f, line)
    assert load_drawing(f) == Drawing([line])


def test_save_is_atomic_and_checks_its_input(tmp_path):
    f = tmp_path / "d.csv"
    save_drawing(f, _drawing(2))
    before = f.read_text()
    with pytest.raises(ValueError, match="dt"):
        save_drawing(f, _drawing(2), dt=0)
    with pytest.raises(ValueError, match="NaN"):
        save_drawing(f, np.full((3, 2), np.nan))
    assert f.read_text() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.csv"]     # no temporary file left


# --------------------------------------------------------------------------- loading


def test_strokes_are_resampled_at_the_rate_and_gaps_come_from_the_times(tmp_path):
    # stroke 3 then stroke 7 (any increasing ints), uneven times, in milliseconds
    f = _write(tmp_path / "ms.csv", "T, X, Y, Stroke\n0,0,0,3\n30,3,0,3\n100,10,0,3\n\n"
                                    "350,0,5,7\n400,0,10,7\n420,0,12,7\n")
    d = load_drawing(f, rate=20, time_unit="ms")
    np.testing.assert_allclose(d.strokes[0][:, 0], [0, 5, 10], atol=1e-12)
    np.testing.assert_allclose(d.strokes[1][:, 1], [5, 10], atol=1e-12)   # 0.07 s: 2 samples
    assert d.gaps == (0.25,)
    assert load_drawing(f, rate=100, time_unit="ms").strokes[0].shape == (11, 2)


def test_a_tap_and_a_short_stroke_are_kept(tmp_path):
    f = _write(tmp_path / "taps.csv", "t,x,y,stroke\n0,0,0,0\n0.5,1,0,0\n0.9,2,2,1\n"
                                      "1.2,3,3,2\n1.22,3.5,3,2\n")
    d = load_drawing(f)
    assert [len(s) for s in d.strokes] == [11, 1, 2]
    assert d.strokes[1].tolist() == [[2.0, 2.0]]
    assert d.strokes[2].tolist() == [[3.0, 3.0], [3.5, 3.0]]        # shorter than a period
    assert d.gaps == (0.4, 0.3)


def test_a_stroke_s_bad_timestamps_are_dropped_with_a_note_naming_it(tmp_path):
    f = _write(tmp_path / "dirty.csv", "t,x,y,stroke\n0,0,0,0\n0.1,1,0,0\n0.2,2,0,0\n"
                                       "0.5,0,0,1\n0.55,1,1,1\n0.55,9,9,1\n0.5,8,8,1\n0.6,2,2,1\n")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        d = load_drawing(f)
    notes = [str(w.message) for w in caught if issubclass(w.category, TimestampWarning)]
    assert notes == [f"{f}, stroke 1: dropped 2 of 5 samples whose time did not increase "
                     "(1 repeated the previous time, 1 ran backwards)"]
    assert caught[0].filename == __file__                     # the note points at the caller
    assert d.strokes[1].tolist() == [[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]
    assert d.gaps == (0.3,)


def test_milliseconds_read_as_seconds_are_noted(tmp_path):
    f = _write(tmp_path / "ms.csv", "t,x,y,stroke\n0,0,0,0\n10,1,0,0\n20,2,0,0\n500,0,1,1\n510,0,2,1\n")
    with pytest.warns(TimestampWarning, match='pass time_unit="ms"'):
        load_drawing(f, rate=1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert load_drawing(f, time_unit="ms").gaps == (0.48,)


def test_a_gap_of_zero_is_a_gap(tmp_path):
    f = _write(tmp_path / "z.csv", "t,x,y,stroke\n0,0,0,0\n0.1,1,0,0\n0.1,5,5,1\n0.2,6,5,1\n")
    assert load_drawing(f).gaps == (0.0,)


@pytest.mark.parametrize("header, rows", [("t,x,y", "0,0,0\n0.05,1,0\n0.1,2,0\n"),
                                          ("t,x,y,z", "0,0,0,1\n0.05,1,0,1\n0.1,2,0,1\n")])
def test_a_trajectory_file_is_a_one_stroke_drawing(tmp_path, header, rows):
    f = _write(tmp_path / "traj.csv", f"{header}\n{rows}")
    d = load_drawing(f)
    assert d.n_strokes == 1 and d.gaps == () and d.dim == len(header.split(",")) - 1
    assert d.strokes[0][:, 0].tolist() == [0.0, 1.0, 2.0]
    g = tmp_path / "traj.npy"
    save_trajectory(g, d.strokes[0])
    assert load_drawing(g).n_strokes == 1


def test_a_trajectory_file_without_times_says_so(tmp_path):
    f = _write(tmp_path / "xy.csv", "x,y\n0,0\n1,0\n")
    with pytest.raises(ValueError, match=r"xy\.csv has no t column"):
        load_drawing(f)


# --------------------------------------------------------------------------- errors


@pytest.mark.parametrize(
    "content, message",
    [
        ("", "the file is empty"),
        ("t,x,y,stroke\n", "no samples"),
        ("t,x,stroke\n0,0,0\n", r"header must be 't,x,y,stroke' or 't,x,y,z,stroke'.*got 't,x,stroke'"),
        ("x,y,stroke\n0,0,0\n1,1,0\n", "header must be"),
        ("t,x,y,stroke\n0,0,0,0\n0.1,oops,0,0\n", r":3: not a number in '0\.1,oops,0,0'"),
        ("t,x,y,stroke\n0,0,0,0\n0.1,0,0\n", ":3: expected 4 values, got 3"),
        ("t,x,y,stroke\n0,0,0,0\n0.1,nan,0,0\n", ":3: NaN or inf in a sample"),
        ("t,x,y,stroke\n0,0,0,0\n0.1,1,0,0.5\n", ":3: stroke must be an integer index, got 0.5"),
        ("t,x,y,stroke\n0,0,0,0\n0.1,1,0,1\n0.2,2,0,0\n",
         ":4: stroke 0 comes back after stroke 1: the samples of a stroke must be contiguous"),
        ("t,x,y,stroke\n0,0,0,2\n0.1,1,0,2\n0.2,2,0,1\n",
         ":4: stroke 1 follows stroke 2: stroke indices must increase"),
        ("t,x,y,stroke\n0,0,0,0\n0.3,1,0,0\n0.2,2,0,1\n0.4,3,0,1\n",
         r":4: stroke 1 starts at t=0\.2 s, before the previous stroke ends \(t=0\.3 s\): "
         "strokes must not overlap"),
    ],
)
def test_bad_files_are_refused_in_one_line_naming_the_file(tmp_path, content, message):
    f = _write(tmp_path / "bad.csv", content)
    with pytest.raises(ValueError, match=message) as info:
        load_drawing(f)
    text = str(info.value)
    assert "\n" not in text and str(f) in text


def test_missing_file_binary_file_and_bad_arguments(tmp_path):
    with pytest.raises(ValueError, match=r"cannot read drawing file .*nope\.csv: no such file"):
        load_drawing(tmp_path / "nope.csv")
    (tmp_path / "bin.csv").write_bytes(b"\xff\xfe\x00junk")
    with pytest.raises(ValueError, match="cannot read drawing file"):
        load_drawing(tmp_path / "bin.csv")
    f = _write(tmp_path / "ok.csv", "t,x,y,stroke\n0,0,0,0\n0.1,1,0,0\n")
    with pytest.raises(ValueError, match="rate"):
        load_drawing(f, rate=0)
    with pytest.raises(ValueError, match=re.escape("time_unit must be 's' or 'ms'")):
        load_drawing(f, time_unit="min")
