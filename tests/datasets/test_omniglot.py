"""p2a.datasets.omniglot: the bundled five alphabets, Omniglot's own layout (zip or folder),
timestamp cleaning, resampling, the pen-up joins, the dev/test split and the loader's errors."""

import zipfile

import numpy as np
import pytest

from p2a.datasets import omniglot
from p2a.datasets.omniglot import DEV_ALPHABETS, TEST_ALPHABETS, half_of, load_omniglot
from p2a.drawing import Drawing

COUNTS = {"Early_Aramaic": 22, "Greek": 24, "Japanese_(katakana)": 47, "Latin": 26, "Sanskrit": 42}

# Two strokes; the first has a repeated (10 ms) and a backward (15 ms) timestamp.
CLEANED_ONE = ("START\n0,0,0\n1,0,10\n5,5,10\n2,0,20\n1.5,0,15\n3,0,30\nBREAK\n"
               "10,10,100\n10,12,150\nBREAK\n")
# The second stroke starts (50 ms) before the first one ends (100 ms); then a dot.
OVERLAPPING = "START\n0,0,0\n4,0,100\nBREAK\n4,4,50\n8,4,90\nBREAK\n9,9,200\nBREAK\n"
FILES = {
    "Alpha/character9/0009_01.txt": CLEANED_ONE,
    "Alpha/character9/0009_02.txt": OVERLAPPING,
    "Alpha/character10/0010_01.txt": "START\n1,1,0\n2,2,40\nBREAK\n",
    "Beta/character01/0101_20.txt": "START\n-1,-2,5\n-3,-4,25\nBREAK\n",
}


def _write_folder(root, files, top="strokes_background"):
    for rel, text in files.items():
        path = root / top / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return root / top


def _write_zip(path, files, top="strokes_background", extra=None):
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for rel, text in files.items():
            z.writestr(f"{top}/{rel}", text)
        for rel, text in (extra or {}).items():
            z.writestr(rel, text)
    return path


@pytest.fixture(scope="module")
def bundled():
    return load_omniglot()


@pytest.fixture
def small(tmp_path):
    junk = {"strokes_background/README.txt": "not a drawing",
            "__MACOSX/strokes_background/Alpha/character9/._0009_01.txt": "\x00\x01"}
    return load_omniglot(_write_zip(tmp_path / "small.zip", FILES, extra=junk))


# --------------------------------------------------------------------------- the bundled set


def test_bundled_set_has_five_alphabets_of_twenty_drawers(bundled):
    assert omniglot.OMNIGLOT_DIR.joinpath("strokes_dev.zip").is_file()
    assert bundled.alphabets == sorted(COUNTS)
    assert {a: len(bundled.characters(a)) for a in bundled.alphabets} == COUNTS
    assert len(bundled) == 3220 == 20 * sum(COUNTS.values())
    for a in bundled.alphabets:
        for c in bundled.characters(a):
            assert [d.drawer for d in bundled.drawings(alphabet=a, character=c)] == list(range(1, 21))
    assert bundled.characters("Latin")[:3] == ["character01", "character02", "character03"]


def test_bundled_drawings_are_sorted_and_cleaned(bundled):
    drawings = bundled.drawings()
    keys = [(d.alphabet, d.character, d.drawer) for d in drawings]
    assert keys == sorted(keys) and len(set(keys)) == len(keys)
    assert bundled.cleaning == {"samples": 450650, "repeated": 765, "backward": 9, "overlapping": 0}
    kept = sum(len(s) for d in drawings for s in d.raw_strokes)
    assert kept == 450650 - 765 - 9
    for d in drawings:
        t = np.concatenate([s[:, 2] for s in d.raw_strokes])
        assert np.all(np.diff(t) > 0)
        assert all(s.shape[1] == 3 and not s.flags.writeable for s in d.raw_strokes)
        assert d.duration == pytest.approx((t[-1] - t[0]) / 1000.0)
    assert sum(d.dropped["repeated"] for d in drawings) == 765
    assert load_omniglot() is bundled   # read once


@pytest.mark.parametrize("rate", [20.0, 50.0])
def test_resampled_strokes_last_their_duration_at_the_rate(bundled, rate):
    for d in bundled.drawings()[::7]:
        for raw, s in zip(d.raw_strokes, d.strokes(rate)):
            if len(raw) == 1:
                assert s.shape == (1, 2)
                continue
            duration = (raw[-1, 2] - raw[0, 2]) / 1000.0
            assert s.shape[1] == 2 and abs(len(s) - (duration * rate + 1)) <= 1
            assert len(s) >= 2
            assert np.allclose(s[0], raw[0, :2]) and np.allclose(s[-1], raw[-1, :2])


def test_joined_passes_through_the_strokes_and_draws_straight_pen_up_moves(bundled):
    rate = 20.0
    multi = [d for d in bundled.drawings(alphabet="Japanese_(katakana)") if d.n_strokes >= 3][:40]
    assert len(multi) == 40
    for d in multi:
        path, pen = d.joined(rate, return_pen=True)
        assert path.shape == (len(pen), 2) and np.array_equal(path, d.joined(rate))
        start = 0
        for i, s in enumerate(d.strokes(rate)):
            assert np.array_equal(path[start:start + len(s)], s) and pen[start:start + len(s)].all()
            end = start + len(s)
            if i == d.n_strokes - 1:
                assert end == len(path)
                break
            gap = d.pen_up_gaps()[i]
            nxt = end + np.argmax(pen[end:])            # the next stroke's first sample
            periods = nxt - (end - 1)
            assert periods >= 1 and abs(periods / rate - gap) <= 0.5 / rate + 1e-9
            move = path[end - 1:nxt + 1]
            steps = np.diff(move, axis=0)               # equal steps: a straight, steady line
            assert np.allclose(steps, steps[0]) and not pen[end:nxt].any()
            start = nxt


def test_split_halves_are_disjoint_and_cover_the_five(bundled):
    assert not set(DEV_ALPHABETS) & set(TEST_ALPHABETS)
    assert set(DEV_ALPHABETS) | set(TEST_ALPHABETS) == set(bundled.alphabets)
    dev, test = bundled.drawings(half="dev"), bundled.drawings(half="test")
    assert len(dev) == 1940 and len(test) == 1280 and len(dev) + len(test) == len(bundled)
    assert {d.alphabet for d in dev} == set(DEV_ALPHABETS) and all(d.half == "dev" for d in dev)
    assert {d.alphabet for d in test} == set(TEST_ALPHABETS)
    assert half_of("Latin") == "dev" and half_of("Sanskrit") == "test" and half_of("Korean") is None
    with pytest.raises(ValueError, match="half must be"):
        bundled.drawings(half="train")


# --------------------------------------------------------------------------- a small set, known values


def test_small_zip_loads_to_the_cleaned_arrays(small):
    assert small.alphabets == ["Alpha", "Beta"]
    assert small.characters("Alpha") == ["character9", "character10"]   # by number
    assert len(small) == 4
    d = small.drawings(alphabet="Alpha", character="character9", drawer=1)[0]
    assert d.n_strokes == 2 and d.half is None
    assert np.array_equal(d.raw_strokes[0], [[0, 0, 0], [1, 0, 10], [2, 0, 20], [3, 0, 30]])
    assert np.array_equal(d.raw_strokes[1], [[10, 10, 100], [10, 12, 150]])
    assert d.dropped == {"repeated": 1, "backward": 1, "overlapping": 0}
    assert d.duration == pytest.approx(0.15) and d.pen_up_gaps() == pytest.approx([0.07])
    o = small.drawings(drawer=2)[0]
    assert o.dropped == {"repeated": 0, "backward": 0, "overlapping": 1}
    assert np.array_equal(o.raw_strokes[1], [[4, 4, 100], [8, 4, 140]])   # shifted by 50 ms
    assert np.array_equal(o.raw_strokes[2], [[9, 9, 200]])
    assert o.pen_up_gaps() == pytest.approx([0.0, 0.06])
    assert small.cleaning == {"samples": 8 + 5 + 2 + 2, "repeated": 1, "backward": 1, "overlapping": 1}
    assert [x.drawer for x in small.drawings(alphabet="Beta")] == [20]


def test_small_strokes_interpolate_in_time(small):
    d = small.drawings(character="character9", drawer=1)[0]
    first, second = d.strokes(rate=100.0)
    assert np.allclose(first, [[0, 0], [1, 0], [2, 0], [3, 0]])
    assert np.allclose(second, [[10, 10], [10, 10.4], [10, 10.8], [10, 11.2], [10, 11.6], [10, 12]])
    assert np.allclose(d.strokes(rate=40.0)[1], [[10, 10], [10, 11], [10, 12]])
    assert np.allclose(d.strokes(rate=20.0)[0], [[0, 0], [3, 0]])   # shorter than a period
    dot = small.drawings(drawer=2)[0].strokes(rate=20.0)[2]
    assert np.array_equal(dot, [[9, 9]])
    with pytest.raises(ValueError, match="rate must be"):
        d.strokes(rate=0)


def test_small_joined_draws_the_pen_up_move(small):
    d = small.drawings(character="character9", drawer=1)[0]
    path, pen = d.joined(rate=100.0, return_pen=True)
    assert path.shape == (4 + 6 + 6, 2)
    assert np.array_equal(pen, [True] * 4 + [False] * 6 + [True] * 6)
    move = path[3:11]                                  # (3, 0) to (10, 10) in 7 periods = 0.07 s
    assert np.allclose(move, np.linspace([3, 0], [10, 10], 8))
    o = small.drawings(drawer=2)[0]                    # a zero gap still takes one period
    path = o.joined(rate=10.0)
    assert np.allclose(path, [[0, 0], [4, 0], [4, 4], [8, 4], [9, 9]])   # no point in between


def test_drawing_holds_the_strokes_and_the_pen_up_gaps(small):
    o = small.drawings(drawer=2)[0]                    # overlapping strokes shifted: a zero gap
    d = o.drawing(rate=10.0)
    assert isinstance(d, Drawing) and d.n_strokes == o.n_strokes == 3
    assert [s.tolist() for s in d.strokes] == [[[0, 0], [4, 0]], [[4, 4], [8, 4]], [[9, 9]]]
    assert d.gaps == pytest.approx((0.0, 0.06))
    with pytest.raises(ValueError, match="rate must be"):
        o.drawing(rate=-1)


def test_bundled_drawings_keep_every_stroke_and_lift_the_pen(bundled):
    drawings = bundled.drawings(alphabet="Latin") + bundled.drawings(alphabet="Sanskrit")[:200]
    lifts = 0
    for o in drawings:
        d = o.drawing()                                # the model's rate, 20 Hz
        assert d.n_strokes == o.n_strokes and len(d.gaps) == o.n_strokes - 1
        assert all(g is not None and g >= 0 for g in d.gaps)
        assert d.gaps == tuple(o.pen_up_gaps())
        assert all(np.array_equal(a, b) for a, b in zip(d.strokes, o.strokes(20.0)))
        lifts += sum(g > 0 for g in d.gaps)
    assert lifts > len(drawings) // 2                   # most of them lift the pen


def test_zip_and_folder_of_the_same_content_load_identically(tmp_path, small):
    folder = load_omniglot(_write_folder(tmp_path / "unpacked", FILES))
    assert folder.alphabets == small.alphabets and folder.cleaning == small.cleaning
    assert len(folder) == len(small)
    for a, b in zip(folder.drawings(), small.drawings()):
        fields = ("alphabet", "character", "drawer", "dropped", "duration")
        assert [getattr(a, f) for f in fields] == [getattr(b, f) for f in fields]
        assert len(a.raw_strokes) == len(b.raw_strokes)
        assert all(np.array_equal(x, y) for x, y in zip(a.raw_strokes, b.raw_strokes))
    alpha = load_omniglot(tmp_path / "unpacked" / "strokes_background" / "Alpha")   # one alphabet's folder
    assert alpha.alphabets == ["Alpha"] and len(alpha) == 3


def test_queries_for_what_is_not_there_say_so(small):
    with pytest.raises(ValueError, match="no alphabet 'Klingon'.*Alpha, Beta"):
        small.characters("Klingon")
    with pytest.raises(ValueError, match="no character 'character10' in Beta"):
        small.drawings(alphabet="Beta", character="character10")
    assert small.drawings(drawer=7) == []


# --------------------------------------------------------------------------- bad input


def _one(tmp_path, text, name="0001_01.txt"):
    return _write_zip(tmp_path / "bad.zip", {f"Alpha/character01/{name}": text})


@pytest.mark.parametrize("text, problem", [
    ("START\n1,2,0\n1,abc,8\nBREAK\n", r"0001_01.txt:3: not a number in '1,abc,8'"),
    ("1,2,0\nSTART\n1,2,8\nBREAK\n", r"0001_01.txt:1: sample before START"),
    ("START\n1,2\nBREAK\n", r"0001_01.txt:2: expected 'x,y,t' \(3 values\), got 2"),
    ("START\n1,2,nan\nBREAK\n", r"0001_01.txt:2: NaN or inf"),
    ("START\n", r"0001_01.txt: the drawing has no samples"),
    ("", r"0001_01.txt: no START line"),
    ("START\nBREAK\n", r"0001_01.txt:2: empty stroke"),
    ("START\n1,2,0\nBREAK\n3,4,9\n", r"0001_01.txt: 1 sample after the last BREAK"),
    ("START\n1,2,0\nBREAK\nSTART\n1,2,9\nBREAK\n", r"0001_01.txt:4: a second START"),
])
def test_a_malformed_file_is_named_with_its_problem(tmp_path, text, problem):
    with pytest.raises(ValueError, match=problem):
        load_omniglot(_one(tmp_path, text))


def test_a_bad_file_among_good_ones_is_found(tmp_path):
    files = dict(FILES, **{"Beta/character01/0101_03.txt": "START\n1,2,0\n1,2,x\nBREAK\n"})
    with pytest.raises(ValueError, match=r"0101_03.txt:3: not a number"):
        load_omniglot(_write_zip(tmp_path / "mixed.zip", files))
    with pytest.raises(ValueError, match=r"0101_03.txt:3: not a number"):
        load_omniglot(_write_folder(tmp_path / "mixed", files))


def test_missing_empty_and_foreign_sources_are_refused(tmp_path):
    with pytest.raises(ValueError, match="no such file or folder"):
        load_omniglot(tmp_path / "nowhere.zip")
    with pytest.raises(ValueError, match="no stroke files"):
        load_omniglot(_write_zip(tmp_path / "empty.zip", {}, extra={"top/README.txt": "hello"}))
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="no stroke files"):
        load_omniglot(tmp_path / "empty")
    (tmp_path / "notes.zip").write_text("not a zip")
    with pytest.raises(ValueError, match="cannot read Omniglot zip .*notes.zip"):
        load_omniglot(tmp_path / "notes.zip")
    with pytest.raises(ValueError, match="drawing.txt: a stroke file's name must be NNNN_DD.txt"):
        load_omniglot(_one(tmp_path, CLEANED_ONE, name="drawing.txt"))


def test_the_same_drawing_twice_is_refused(tmp_path):
    path = tmp_path / "twice.zip"
    with zipfile.ZipFile(path, "w") as z:
        for top in ("strokes_background", "copy"):
            z.writestr(f"{top}/Alpha/character01/0001_01.txt", CLEANED_ONE)
    with pytest.raises(ValueError, match="the same drawing"):
        load_omniglot(path)
