"""A user's own recordings: time-stamped CSVs (tablet-like, 100 Hz, uneven, in seconds or
milliseconds, 2-D and 3-D) loaded at a fixed rate, 3-D resampling, the CSV's times, plain
error messages, and the README's own-data block run as written."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
import pytest

from p2a.datasets.demos import TimestampWarning, load_trajectory, resample, save_trajectory

HZ = 100.0          # the recording's nominal rate
DURATION = 1.6      # seconds: a fast stroke
REPEATED, BACKWARD = 40, 90   # indices of the corrupted timestamps
ON_CURVE = 0.1      # pixels: linear interpolation of the 100 Hz samples stays this close to the curve


def _curve(t: np.ndarray, dim: int = 2) -> np.ndarray:
    """A smooth stroke in pixels (and a height in 3-D), as a function of time in seconds."""
    s = t / DURATION
    x = 300.0 + 200.0 * s * np.cos(4.0 * s)
    y = 200.0 + 120.0 * np.sin(5.0 * s) + 80.0 * s
    cols = [x, y] if dim == 2 else [x, y, 50.0 * np.sin(3.0 * s)]
    return np.column_stack(cols)


def _recording(dim: int = 2, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A tablet's samples: true times (jittered 100 Hz), the recorded times (one repeats the
    previous, one runs backwards) and the positions at the true times."""
    rng = np.random.default_rng(seed)
    true_t = np.concatenate([[0.0], np.cumsum(rng.uniform(0.6, 1.4, int(DURATION * HZ)) / HZ)])
    stamps = true_t.copy()
    stamps[REPEATED] = stamps[REPEATED - 1]
    stamps[BACKWARD] = stamps[BACKWARD - 1] - 0.003
    return true_t, stamps, _curve(true_t, dim)


def _write(path: Path, stamps: np.ndarray, pos: np.ndarray, time_scale: float = 1.0) -> Path:
    """A CSV ``t,x,y`` or ``t,x,y,z`` with the times multiplied by ``time_scale``."""
    header = "t,x,y" if pos.shape[1] == 2 else "t,x,y,z"
    rows = [",".join(repr(float(v)) for v in (t * time_scale, *p)) for t, p in zip(stamps, pos)]
    path.write_text("\n".join([header, *rows]) + "\n")
    return path


def _line_file(tmp_path: Path) -> Path:
    """A small, evenly timed file ``t,x,y``."""
    f = tmp_path / "line.csv"
    save_trajectory(f, [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    return f


def _load_quietly(path, **kwargs):
    """``load_trajectory`` and the :class:`TimestampWarning` messages it gave."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = load_trajectory(path, **kwargs)
    return out, [str(w.message) for w in caught if issubclass(w.category, TimestampWarning)]


# --------------------------------------------------------------------------- rate=


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("rate", [20, 50])
def test_an_uneven_100_hz_stroke_loads_at_the_rate(tmp_path, dim, rate):
    true_t, stamps, pos = _recording(dim)
    f = _write(tmp_path / "stroke.csv", stamps, pos)
    (out, t), notes = _load_quietly(f, rate=rate, return_times=True)
    duration = true_t[-1] - true_t[0]
    assert out.shape[1] == dim
    assert abs(len(out) - duration * rate) <= 2, (len(out), duration * rate)
    np.testing.assert_allclose(np.diff(t), 1.0 / rate, rtol=1e-9)
    # interpolated between the kept samples: on the curve at the resampled times, to
    # a fraction of a pixel (the stroke moves ~3 px per 10 ms sample)
    np.testing.assert_allclose(out, _curve(t, dim), rtol=0, atol=ON_CURVE)
    assert notes == [f"{f}: dropped 2 of {len(stamps)} samples whose time did not increase "
                     "(1 repeated the previous time, 1 ran backwards)"]


def test_the_corrupted_samples_would_have_pulled_the_stroke_off_the_curve():
    """The check above can fail: kept in time order, the two bad samples move the stroke."""
    _, stamps, pos = _recording()
    order = np.argsort(stamps, kind="stable")
    stamps, pos = stamps[order], pos[order]
    stamps[REPEATED] += 1e-4
    naive = resample(pos, times=stamps, dt=0.01)
    t = stamps[0] + 0.01 * np.arange(len(naive))
    assert np.abs(naive - _curve(t)).max() > 4 * ON_CURVE


def test_only_repeated_times_are_reported_as_such(tmp_path):
    f = tmp_path / "twice.csv"
    f.write_text("t,x,y\n0,0,0\n0.01,1,0\n0.01,5,5\n0.02,2,0\n0.03,3,0\n")
    (out, t), notes = _load_quietly(f, rate=100, return_times=True)
    np.testing.assert_allclose(out[:, 0], [0.0, 1.0, 2.0, 3.0])
    np.testing.assert_allclose(t, [0.0, 0.01, 0.02, 0.03])
    assert notes == [f"{f}: dropped 1 of 5 samples whose time did not increase "
                     "(1 repeated the previous time)"]


def test_a_clean_file_loads_at_the_rate_without_a_warning(tmp_path):
    f = tmp_path / "even.csv"
    save_trajectory(f, _curve(np.arange(0.0, DURATION, 0.01)), dt=0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = load_trajectory(f, rate=20)
    np.testing.assert_allclose(out, _curve(0.05 * np.arange(len(out))), rtol=0, atol=ON_CURVE)
    assert len(out) == 32   # 1.59 s at 20 Hz: samples 0 .. 1.55 s


@pytest.mark.parametrize("rate, match", [(-1, "rate must be a positive number, got -1"),
                                         (0, "rate must be a positive number, got 0"),
                                         (np.float64(-2.5), "rate must be a positive number, got -2.5$"),
                                         ("fast", "rate must be a positive number, got 'fast'")])
def test_a_bad_rate_is_refused(tmp_path, rate, match):
    f = _line_file(tmp_path)
    with pytest.raises(ValueError, match=match):
        load_trajectory(f, rate=rate)


def test_rate_for_a_file_without_times_says_what_to_use(tmp_path):
    f = tmp_path / "xy.csv"
    f.write_text("x,y\n0,0\n1,0\n2,1\n")
    with pytest.raises(ValueError, match=re.escape(f"{f} has no t column, so there is no time to "
                                                   "resample by at rate=20")) as info:
        load_trajectory(f, rate=20)
    assert "resample(points, pen_speed=...)" in str(info.value)
    assert load_trajectory(f).shape == (3, 2)   # without rate: as read


def test_a_stroke_shorter_than_one_period_is_refused(tmp_path):
    f = tmp_path / "dot.csv"
    f.write_text("t,x,y\n0,0,0\n0.01,1,0\n0.02,2,0\n")
    with pytest.raises(ValueError, match=r"lasts 0\.02 s, less than one period at rate=20"):
        load_trajectory(f, rate=20)


def test_nothing_left_after_cleaning_is_refused(tmp_path):
    f = tmp_path / "stuck.csv"
    f.write_text("t,x,y\n0.5,0,0\n0.5,1,0\n0.4,2,0\n")
    with pytest.raises(ValueError, match=r"stuck\.csv: 1 sample left once times that do not "
                                         r"increase are dropped, at least 2 are needed"):
        _load_quietly(f, rate=20)


# --------------------------------------------------------------------------- time_unit=


def test_milliseconds_warn_without_time_unit_and_load_with_it(tmp_path):
    _, stamps, pos = _recording()
    seconds = _write(tmp_path / "s.csv", stamps, pos)
    millis = _write(tmp_path / "ms.csv", stamps, pos, time_scale=1000.0)
    (wrong, _), notes = _load_quietly(millis, rate=20, return_times=True)
    assert len(wrong) > 100 * DURATION * 20           # read as seconds: a half-hour stroke
    assert any('pass time_unit="ms"' in n for n in notes), notes
    (ok, t_ms), _ = _load_quietly(millis, rate=20, time_unit="ms", return_times=True)
    (ref, t_s), _ = _load_quietly(seconds, rate=20, return_times=True)
    assert ok.shape == ref.shape
    np.testing.assert_allclose(ok, ref, rtol=0, atol=1e-9)
    np.testing.assert_allclose(t_ms, t_s, rtol=0, atol=1e-12)


def test_a_short_stroke_in_milliseconds_warns_by_its_period(tmp_path):
    t = np.concatenate([[0.0], np.cumsum(np.random.default_rng(2).uniform(6.0, 14.0, 30))])  # ~0.3 s
    f = _write(tmp_path / "short_ms.csv", t, _curve(t / 1000.0))
    (pos, _), notes = _load_quietly(f, rate=20, return_times=True)
    assert len(pos) > 1000                                   # ~300 "seconds" at 20 Hz
    assert len(notes) == 1, notes
    said = re.fullmatch(re.escape(f"{f}: the t column does not look like seconds (median period ")
                        + r"([\d.]+), span ([\d.]+)\): if it is in milliseconds, pass time_unit=\"ms\"",
                        notes[0])
    assert said and 6 < float(said[1]) < 14 and float(said[2]) < 600   # by the period, not the span
    (pos, _), notes = _load_quietly(f, rate=20, time_unit="ms", return_times=True)
    assert abs(len(pos) - t[-1] / 1000.0 * 20) <= 1 and notes == []


def test_milliseconds_without_rate_warn_too(tmp_path):
    t = 10.0 * np.arange(50)                                  # 100 Hz, in ms
    f = _write(tmp_path / "even_ms.csv", t, _curve(t / 1000.0))
    (pos, times), notes = _load_quietly(f, return_times=True)
    assert len(pos) == 50 and times[-1] == 490.0             # as read
    assert notes == [f'{f}: the t column does not look like seconds (median period 10, span 490): '
                     'if it is in milliseconds, pass time_unit="ms"']
    (_, seconds), notes = _load_quietly(f, time_unit="ms", return_times=True)
    np.testing.assert_allclose(seconds, t / 1000.0)
    assert notes == []


@pytest.mark.parametrize("unit", ["min", "S", "us", None, 1000])
def test_other_time_units_are_refused(tmp_path, unit):
    f = _line_file(tmp_path)
    with pytest.raises(ValueError, match=r"time_unit must be 's' or 'ms' \(seconds or milliseconds\), "
                                         rf"got {re.escape(repr(unit))}"):
        load_trajectory(f, rate=20, time_unit=unit)
    with pytest.raises(ValueError, match="time_unit must be"):
        load_trajectory(f, time_unit=unit)


# --------------------------------------------------------------------------- without rate


def test_uneven_times_without_rate_are_returned_as_read_with_advice(tmp_path):
    rng = np.random.default_rng(3)
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(0.005, 0.015, 60))])
    f = _write(tmp_path / "uneven.csv", t, _curve(t))
    (pos, times), notes = _load_quietly(f, return_times=True)
    assert len(pos) == 61
    np.testing.assert_array_equal(times, t)
    assert len(notes) == 1 and notes[0].startswith(f"{f}: the samples are unevenly spaced in time")
    assert "pass rate= (e.g. rate=20)" in notes[0]


def test_even_times_without_rate_load_silently(tmp_path):
    f = tmp_path / "even.csv"
    save_trajectory(f, _curve(np.arange(0.0, 1.0, 0.05)))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert load_trajectory(f).shape == (20, 2)


def test_unordered_times_without_rate_are_refused_pointing_at_rate(tmp_path):
    _, stamps, pos = _recording()
    f = _write(tmp_path / "bad.csv", stamps, pos)
    with pytest.raises(ValueError, match=rf"times\[{REPEATED - 1}\]=0\.\d+, times\[{REPEATED}\]=0\.\d+\); "
                                         r"pass rate= to drop such samples") as info:
        load_trajectory(f)
    assert "np.float64" not in str(info.value)


# --------------------------------------------------------------------------- resample in 3-D


def test_resample_3d_by_times():
    helix = [[1.0, 0.0, 0.0], [0.0, 1.0, 1.0], [-1.0, 0.0, 2.0], [0.0, -1.0, 4.0]]
    out = resample(helix, times=[0.0, 0.1, 0.3, 0.4], dt=0.05)
    assert out.shape == (9, 3)
    np.testing.assert_allclose(out[1], [0.5, 0.5, 0.5])          # halfway to the second sample
    np.testing.assert_allclose(out[4], [-0.5, 0.5, 1.5])         # t = 0.2, halfway along the second gap
    np.testing.assert_allclose(out[-1], helix[-1])


def test_resample_3d_by_pen_speed():
    corner = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.03], [0.04, 0.0, 0.03]])
    out = resample(corner, pen_speed=0.02, dt=0.05)               # 1 mm steps over 70 mm
    assert out.shape == (71, 3)
    steps = np.linalg.norm(np.diff(out, axis=0), axis=1)
    np.testing.assert_allclose(steps[:30], 1e-3, rtol=1e-9)       # straight up the first leg
    assert np.all(steps <= 1e-3 + 1e-12)
    np.testing.assert_allclose(out[30], corner[1], atol=1e-12)
    np.testing.assert_allclose(out[-1], corner[-1])


# --------------------------------------------------------------------------- CSV times


def test_csv_times_are_written_short_and_positions_exactly(tmp_path):
    pos = np.random.default_rng(5).normal(size=(40, 3)) / 7.0
    f = tmp_path / "short.csv"
    save_trajectory(f, pos)
    text = f.read_text()
    times = [line.split(",")[0] for line in text.splitlines()[1:]]
    assert times[:4] == ["0.0", "0.05", "0.1", "0.15"] and times[-1] == "1.95"
    assert "0.050000000000000003" not in text and "0.15000000000000002" not in text
    back, t = load_trajectory(f, return_times=True)
    np.testing.assert_array_equal(back, pos)
    np.testing.assert_allclose(t, 0.05 * np.arange(40), rtol=0, atol=1e-12)


# --------------------------------------------------------------------------- messages


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: resample([[0, 0], [1, 0]], times=[0.0, 1.0], dt=np.float64(-0.05)),
         "dt must be a positive number, got -0.05$"),
        (lambda: resample([[0, 0], [1, 0]], pen_speed=np.float32(0.0)),
         "pen_speed must be a positive number, got 0.0$"),
        (lambda: resample([[0, 0], [1, 0], [2, 0]], times=np.array([0.0, 1.0, 1.0])),
         r"\(times\[1\]=1\.0, times\[2\]=1\.0\)$"),
        (lambda: resample([[0, 0]], pen_speed=1.0), "points has 1 sample, at least 2 are needed$"),
        (lambda: save_trajectory("never.csv", np.zeros((0, 3))), "positions has 0 samples, at least 2"),
    ],
)
def test_messages_print_plain_numbers_and_count_right(call, match):
    with pytest.raises(ValueError, match=match) as info:
        call()
    assert "np." not in str(info.value)


# --------------------------------------------------------------------------- the README's block

def _readme_block() -> str:
    """The README's "Your own data" block, as the README has it (the test below runs it)."""
    text = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    section = text.split("## Your own data", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    assert len(blocks) == 1, "the README's own-data section holds one python block"
    return blocks[0]


def _pen_csv(path: Path, frac: float, duration: float, seed: int, move=(0.0, 0.0), scale=1.0):
    """A 100 Hz tablet stroke of the test curve (pixels), drawn over ``duration`` seconds and
    stopped at ``frac`` of it, moved and scaled, with one repeated timestamp."""
    rng = np.random.default_rng(seed)
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(0.6, 1.4, int(duration * frac * HZ)) / HZ)])
    xy = _curve(t * DURATION / duration) * scale + np.asarray(move)
    t[len(t) // 2] = t[len(t) // 2 - 1]
    _write(path, t, xy)


def test_the_readme_block_runs_as_written(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _pen_csv(tmp_path / "my_demo.csv", frac=1.0, duration=DURATION, seed=0)
    _pen_csv(tmp_path / "my_prompt.csv", frac=0.4, duration=1.2 * DURATION, seed=1,
             move=(40.0, -25.0), scale=1.2)
    namespace: dict = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TimestampWarning)   # the repeated timestamps are noted
        exec(compile(_readme_block(), "README.md", "exec"), namespace)
    demo, prompt, pred = namespace["demo"], namespace["prompt"], namespace["pred"]
    assert abs(len(demo) - DURATION * 50) <= 2 and demo.shape[1] == 2
    assert abs(len(prompt) - 0.4 * 1.2 * DURATION * 50) <= 2
    assert pred.positions.shape[1] == 2 and pred.steps > 10
    rest = _curve(np.linspace(0.4, 1.0, 200) * DURATION) * 1.2 + np.array([40.0, -25.0])
    assert np.linalg.norm(pred.positions[-1] - rest[-1]) < 0.05 * np.ptp(rest, axis=0).max()
    assert (tmp_path / "demo_50hz.csv").read_text().splitlines()[2].startswith("0.02,")
    assert namespace["even"].shape == (2, 3) and namespace["walk"].shape[1] == 3
    np.testing.assert_allclose(namespace["even"][1], [20.0, 7 + 8 / 13, 2.0])   # t = 0.02 s
