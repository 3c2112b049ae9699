
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from p2a.skills.dollar import (
    DollarOne,
    DollarP,
    DollarResult,
    golden_section_distances,
    greedy_cloud_distances,
    resample,
    resample_strokes,
)

# ------------------------------------------------------------------ synthetic shapes

def _polyline(*vertices) -> np.ndarray:
    """A dense path through ``vertices`` (straight segments, 200 samples each)."""
    v = np.asarray(vertices, float)
    s = np.linspace(0, 1, 200)[:, None]
    return np.concatenate([a + s * (b - a) for a, b in zip(v[:-1], v[1:])])


def _arc(centre, radius, start, stop, samples=400) -> np.ndarray:
    a = np.linspace(start, stop, samples)
    return np.asarray(centre) + radius * np.c_[np.cos(a), np.sin(a)]


def _spiral() -> np.ndarray:
    t = np.linspace(0, 1, 800)
    return (0.2 + t)[:, None] * np.c_[np.cos(4 * np.pi * t), np.sin(4 * np.pi * t)]


def _u() -> np.ndarray:
    """A "u": down the left arm, round the bottom, up the right arm."""
    return np.concatenate([_polyline((-1, 1), (-1, 0)), _arc((0, 0), 1, np.pi, 2 * np.pi),
                           _polyline((1, 0), (1, 1))])


SHAPES = {
    "circle": _arc((0, 0), 1, 0, 2 * np.pi),
    "line": _polyline((0, 0), (1, 0)),
    "zigzag": _polyline((0, 0), (0.25, 0.5), (0.5, 0), (0.75, 0.5), (1, 0)),
    "triangle": _polyline((0, 0), (1, 0), (0.5, 0.87), (0, 0)),
    "spiral": _spiral(),
    "check": _polyline((0, 0.4), (0.3, 0), (1, 1)),
}


def sample(dense: np.ndarray, samples: int, warp: float = 1.0) -> np.ndarray:
    """``samples`` points along ``dense`` at arc-length fractions u**warp (warp ≠ 1: the pen
    speeds up or slows down along the path)."""
    s = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))])
    keep = np.concatenate([[True], np.diff(s) > 0])
    s, dense = s[keep], dense[keep]
    at = np.linspace(0, 1, samples) ** warp * s[-1]
    return np.c_[np.interp(at, s, dense[:, 0]), np.interp(at, s, dense[:, 1])]


def moved(points: np.ndarray, angle: float = 0.0, scale: float = 1.0, shift=(0.0, 0.0)) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return scale * points @ np.array([[c, s], [-s, c]]) + np.asarray(shift)


def _recognisers():
    made = {"$1": DollarOne(), "$1 upright": DollarOne(rotation_invariant=False), "$P": DollarP()}
    for rec in made.values():
        for name, dense in SHAPES.items():
            rec.add(name, sample(dense, 150))
    return made


RECOGNISERS = _recognisers()


# ------------------------------------------------------------------ recognition

@pytest.mark.parametrize("kind", ["$1", "$1 upright", "$P"])
@pytest.mark.parametrize("name", sorted(SHAPES))
def test_a_moved_scaled_template_is_recognised(kind, name):
    prompt = moved(sample(SHAPES[name], 97, warp=1.4), scale=2.5, shift=(4.0, -3.0))
    result = RECOGNISERS[kind].classify(prompt)
    assert isinstance(result, DollarResult)
    assert result.best == name, result.scores
    assert list(result.scores) == sorted(result.scores, key=result.scores.get)   # closest first
    assert set(result.scores) == set(SHAPES)


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_the_rotation_invariant_one_recognises_a_template_turned_by_30_degrees(name):
    prompt = moved(sample(SHAPES[name], 120, warp=0.8), np.radians(30), 0.4, (-2.0, 9.0))
    result = RECOGNISERS["$1"].classify(prompt)
    assert result.best == name, result.scores
    assert 0.8 < result.score_of_best <= 1.0


def test_one_scores_an_exact_copy_near_one_and_p_gives_no_score():
    copy = sample(SHAPES["zigzag"], 150)
    assert RECOGNISERS["$1"].classify(copy).score_of_best > 0.99
    assert RECOGNISERS["$1 upright"].classify(copy).score_of_best == pytest.approx(1.0)
    p = RECOGNISERS["$P"].classify(copy)
    assert p.score_of_best is None and p.scores["zigzag"] == pytest.approx(0.0, abs=1e-9)


def test_the_upright_one_tells_a_u_from_an_n_and_the_rotation_invariant_one_cannot():
    u = sample(_u(), 120)
    n = -u                                        # the same curve turned by 180°
    upright, invariant = DollarOne(rotation_invariant=False), DollarOne()
    for rec in (upright, invariant):
        rec.add("u", u)
        rec.add("n", n)
    prompt_u = moved(sample(_u(), 83, 1.2), scale=3.0, shift=(1, 1))
    prompt_n = moved(-sample(_u(), 71), scale=0.5)
    assert upright.classify(prompt_u).best == "u" and upright.classify(prompt_n).best == "n"
    gap = upright.classify(prompt_u).scores
    assert gap["n"] > 10 * gap["u"]
    same = invariant.classify(prompt_u).scores    # once turned to its indicative angle, n is u
    assert same["u"] == pytest.approx(same["n"], rel=1e-6, abs=1e-6)


def _bars(*segments) -> list[np.ndarray]:
    return [sample(_polyline(a, b), 40) for a, b in segments]


STROKED = {
    "x": _bars(((0, 0), (1, 1)), ((1, 0), (0, 1))),
    "+": _bars(((0.5, 0), (0.5, 1)), ((0, 0.5), (1, 0.5))),
    "T": _bars(((0, 1), (1, 1)), ((0.5, 1), (0.5, 0))),
    "=": _bars(((0, 0.7), (1, 0.7)), ((0, 0.3), (1, 0.3))),
    "L": _bars(((0, 1), (0, 0)), ((0, 0), (0.7, 0))),
}


@pytest.mark.parametrize("name", ["x", "+", "T"])
@pytest.mark.parametrize("order", [(0, 1), (1, 0)])
@pytest.mark.parametrize("flips", [(False, False), (True, False), (False, True), (True, True)])
def test_p_is_invariant_to_stroke_order_and_direction(name, order, flips):
    p = DollarP()
    for key, strokes in STROKED.items():
        p.add(key, strokes)
    strokes = [STROKED[name][i] for i in order]
    strokes = [s[::-1] if flip else s for s, flip in zip(strokes, flips)]
    prompt = [moved(s, scale=1.8, shift=(-5, 2)) for s in strokes]
    assert p.classify(prompt).best == name


def test_several_templates_of_a_name_score_as_their_best():
    rec, line_only = DollarP(), DollarP()
    rec.add("stroke", sample(SHAPES["circle"], 100))
    rec.add("stroke", sample(SHAPES["line"], 100))
    rec.add("zig", sample(SHAPES["zigzag"], 100))
    line_only.add("stroke", sample(SHAPES["line"], 100))
    assert len(rec) == 2 and rec.templates == 3 and rec.names == ["stroke", "zig"]
    prompt = moved(sample(SHAPES["line"], 64, 1.3), scale=3.0)
    result = rec.classify(prompt)
    assert result.best == "stroke" and list(result.scores) == ["stroke", "zig"]
    assert result.scores["stroke"] == pytest.approx(line_only.classify(prompt).scores["stroke"])


def test_one_joins_several_strokes_in_drawing_order():
    rec = DollarOne()
    two = [sample(_polyline((0, 0), (1, 0)), 30), sample(_polyline((1, 1), (0, 1)), 30)]
    rec.add("joined", two)
    rec.add("zigzag", sample(SHAPES["zigzag"], 100))
    path = np.concatenate(two)                    # one stroke along the same path, jump included
    assert rec.classify(path).best == "joined"
    assert rec.classify(path).scores["joined"] == pytest.approx(rec.classify(two).scores["joined"])


# ------------------------------------------------------------------ the matchers, one template at a time

def _turn(points, angle):
    return moved(points, angle)


def _path_distance(a, b) -> float:
    return float(np.mean(np.linalg.norm(a - b, axis=1)))


def _golden_section_one(candidate, template) -> float:
    """$1's search for one template (±45° to 2°), step by step as the paper writes it."""
    phi, precision = 0.5 * (np.sqrt(5) - 1), np.radians(2)
    a, b = -np.radians(45), np.radians(45)
    x1, x2 = phi * a + (1 - phi) * b, (1 - phi) * a + phi * b
    f1, f2 = _path_distance(_turn(candidate, x1), template), _path_distance(_turn(candidate, x2), template)
    while abs(b - a) > precision:
        if f1 < f2:
            b, x2, f2 = x2, x1, f1
            x1 = phi * a + (1 - phi) * b
            f1 = _path_distance(_turn(candidate, x1), template)
        else:
            a, x1, f1 = x1, x2, f2
            x2 = (1 - phi) * a + phi * b
            f2 = _path_distance(_turn(candidate, x2), template)
    return min(f1, f2)


def _cloud_distance_one(a, b, start) -> float:
    n, taken, total = len(a), np.zeros(len(a), bool), 0.0
    for step in range(n):
        i = (start + step) % n
        gaps = np.where(taken, np.inf, np.linalg.norm(b - a[i], axis=1))
        j = int(gaps.argmin())
        total += (1 - step / n) * gaps[j]
        taken[j] = True
    return total


def _greedy_one(a, b) -> float:
    """$P's greedy cloud match for one template, point by point as the paper writes it."""
    step = int(np.floor(len(a) ** 0.5))
    starts = range(0, len(a), step)
    return min(min(_cloud_distance_one(a, b, s), _cloud_distance_one(b, a, s)) for s in starts)


def test_the_batched_matchers_agree_with_the_papers_one_template_loops():
    rng = np.random.default_rng(3)
    candidate, templates = rng.normal(size=(32, 2)), rng.normal(size=(6, 32, 2))
    templates[0] = _turn(candidate, np.radians(25)) + rng.normal(0, 0.01, (32, 2))
    want = [_golden_section_one(candidate, t) for t in templates]
    assert np.allclose(golden_section_distances(candidate, templates), want, rtol=1e-12)
    want = [_greedy_one(candidate, t) for t in templates]
    assert np.allclose(greedy_cloud_distances(candidate, templates), want, rtol=1e-12)
    # both directions are tried, so the cloud distance is symmetric
    assert greedy_cloud_distances(templates[1], candidate[None])[0] == pytest.approx(want[1])


def test_the_search_finds_a_rotation_within_45_degrees():
    shape = DollarOne().normalise(sample(SHAPES["check"], 100))
    for degrees in (-40, -12, 5, 33):
        template = _turn(shape, np.radians(degrees))[None]
        found = golden_section_distances(shape, template)[0]
        assert found < 0.1 * _path_distance(shape, template[0])
        assert found <= 1.01 * _path_distance(_turn(shape, np.radians(-degrees)), template[0]) + 2.0


def test_classify_searches_the_rotation_the_indicative_angle_leaves():
    """A spiral starts near its centroid: dropping its first samples turns its indicative angle
    much more than its shape, and the search turns it back."""
    rec, template = DollarOne(), sample(SHAPES["spiral"], 150)
    rec.add("spiral", template)
    prompt = sample(SHAPES["spiral"][20:], 120)
    found = rec.classify(prompt).scores["spiral"]
    seen, kept = rec.normalise(prompt), rec.normalise(template)
    assert found < 0.6 * _path_distance(seen, kept)
    assert found == pytest.approx(golden_section_distances(seen, kept[None])[0])


def test_one_scales_a_near_straight_stroke_uniformly_and_others_to_the_square():
    rng = np.random.default_rng(7)
    wobbly = sample(SHAPES["line"], 100) + rng.normal(0, 1e-3, (100, 2))
    for stroke in (sample(SHAPES["line"], 100), wobbly):
        width, height = np.ptp(DollarOne().normalise(stroke), axis=0)
        assert width == pytest.approx(250.0) and height < 2.0      # not blown up to 250
    assert np.allclose(np.ptp(DollarOne().normalise(sample(SHAPES["triangle"], 100)), axis=0), 250.0)
    assert np.allclose(DollarOne().normalise(wobbly).mean(axis=0), 0.0, atol=1e-9)


# ------------------------------------------------------------------ resampling

def test_resampling_spaces_n_points_equally_along_a_bent_path():
    bent = np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0], [3.0, 4.0]])   # length 7, arc = x + y
    eight = resample(bent, 8)
    assert np.allclose(eight, [[0, 0], [1, 0], [2, 0], [3, 0], [3, 1], [3, 2], [3, 3], [3, 4]])
    five = resample(bent, 5)
    assert five.shape == (5, 2)
    assert np.allclose(np.diff(five.sum(axis=1)), 7 / 4)         # 1.75 apart along the path
    assert np.allclose(five[:, 0], np.minimum(five.sum(axis=1), 3))  # and on it


@pytest.mark.parametrize("n", [2, 3, 17, 32, 64, 129])
def test_resampling_gives_exactly_n_points_at_equal_steps(n):
    rng = np.random.default_rng(n)
    x = np.sort(np.r_[0, rng.uniform(0, 5, 40), 5])             # uneven pen speed on a line
    line = np.c_[x, 0.5 * x] + [1.0, 2.0]
    pts = resample(line, n)
    assert pts.shape == (n, 2)
    steps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    assert np.allclose(steps, np.hypot(5, 2.5) / (n - 1))
    circle = resample(sample(SHAPES["circle"], 3000, warp=1.7), n)
    assert circle.shape == (n, 2)
    if n > 2:
        chords = np.linalg.norm(np.diff(circle, axis=0), axis=1)
        assert np.allclose(chords, chords.mean(), rtol=1e-4)


def test_resampling_strokes_together_keeps_their_ids_and_skips_the_gaps():
    strokes = [np.array([[0.0, 0.0], [2.0, 0.0]]), np.array([[9.0, 9.0]]),   # a dot: no length
               np.array([[0.0, 5.0], [2.0, 5.0], [2.0, 6.0]])]
    pts, ids = resample_strokes(strokes, 6)
    assert pts.shape == (6, 2) and ids.tolist() == [0, 0, 0, 2, 2, 2]
    assert np.allclose(pts, [[0, 0], [1, 0], [2, 0], [1, 5], [2, 5], [2, 6]])


# ------------------------------------------------------------------ invariance (property)

@pytest.mark.parametrize("kind", sorted(RECOGNISERS))
@settings(max_examples=40, deadline=None)
@given(name=st.sampled_from(sorted(SHAPES)), seed=st.integers(0, 2**16),
       scale=st.floats(0.05, 20.0), dx=st.floats(-100.0, 100.0), dy=st.floats(-100.0, 100.0))
def test_scores_are_invariant_to_translation_and_uniform_scale(kind, name, seed, scale, dx, dy):
    noisy = sample(SHAPES[name], 80) + np.random.default_rng(seed).normal(0, 0.01, (80, 2))
    rec = RECOGNISERS[kind]
    here, there = rec.classify(noisy), rec.classify(moved(noisy, scale=scale, shift=(dx, dy)))
    assert list(here.scores) == list(there.scores)
    assert np.allclose(list(here.scores.values()), list(there.scores.values()), rtol=1e-6, atol=1e-6)


# ------------------------------------------------------------------ bad input

GOOD = sample(SHAPES["zigzag"], 50)


@pytest.mark.parametrize("make", [DollarOne, DollarP])
@pytest.mark.parametrize("gesture, message", [
    ([[0.0, 0.0], [np.nan, 1.0]], "NaN or inf"),
    ([[0.0, 0.0], [np.inf, 1.0]], "NaN or inf"),
    (np.zeros((5, 3)), r"shape \(T, 2\)"),
    (np.zeros(5), r"shape \(T, 2\)"),
    ([[0.0, 1.0]], "1 sample, at least 2"),
    (np.ones((6, 2)), "does not move"),
    ([], "no strokes"),
    ([GOOD, np.zeros((0, 2))], "stroke 1 has 0 samples"),
    ("zigzag", "numeric|shape"),
])
def test_bad_gestures_raise_value_errors_naming_the_problem(make, gesture, message):
    rec = make()
    with pytest.raises(ValueError, match=message):
        rec.add("bad", gesture)
    rec.add("good", GOOD)
    with pytest.raises(ValueError, match=message):
        rec.classify(gesture)
    assert rec.templates == 1


def test_strokes_that_stay_put_do_not_move_p_but_their_jumps_move_one():
    dots = [np.ones((3, 2)), np.full((4, 2), 2.0)]
    with pytest.raises(ValueError, match="does not move"):
        DollarP().add("dots", dots)
    one = DollarOne()
    one.add("dots", dots)                         # $1's path: the jump from one dot to the next
    assert one.classify([[0, 0], [1, 1]]).best == "dots"


@pytest.mark.parametrize("make", [DollarOne, DollarP])
def test_an_empty_recogniser_and_an_empty_name_raise(make):
    rec = make()
    with pytest.raises(ValueError, match="no templates"):
        rec.classify(GOOD)
    for name in ("", "   ", None, 3):
        with pytest.raises(ValueError, match="name must be a non-empty string"):
            rec.add(name, GOOD)
    assert len(rec) == 0


@pytest.mark.parametrize("kwargs, message", [
    ({"points": 1}, "points"), ({"points": 2.5}, "points"), ({"square_size": 0}, "square_size"),
    ({"square_size": np.nan}, "square_size"), ({"rotation_invariant": "no"}, "rotation_invariant"),
])
def test_bad_settings_raise(kwargs, message):
    with pytest.raises(ValueError, match=message):
        DollarOne(**kwargs)
    if set(kwargs) == {"points"}:
        with pytest.raises(ValueError, match=message):
            DollarP(**kwargs)
