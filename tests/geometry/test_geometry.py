import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from p2a.alignment.base import make_alignment
from p2a.alignment.paper import PaperAlignment
from p2a.alignment.procrustes import ProcrustesAlignment
from p2a.geometry.paths import arc_length_resample, polar_features, start_heading
from p2a.geometry.similarity import Similarity, rotation

sims = st.builds(lambda s, a, x, y: Similarity(s, a, np.array([x, y])),
                 st.floats(0.1, 10), st.floats(-np.pi, np.pi), st.floats(-5, 5), st.floats(-5, 5))


@settings(max_examples=30, deadline=None, derandomize=True)
@given(sims, sims)
def test_similarity_inverse_and_compose(a, b):
    pts = np.random.default_rng(0).normal(size=(7, 2))
    assert np.allclose(a.inverse().apply(a.apply(pts)), pts, atol=1e-9)
    assert np.allclose(a.compose(b).apply(pts), a.apply(b.apply(pts)), atol=1e-8)


def test_similarity_rejects_bad_scale():
    with pytest.raises(ValueError, match="scale"):
        Similarity(0.0)
    with pytest.raises(ValueError, match="scale"):
        Similarity(float("nan"))


def test_polar_features_are_relative_to_heading():
    pts = np.array([[1.0, 1.0], [2.0, 2.0], [1.0, 2.0]])
    r, th = polar_features(pts, pts[0], np.pi / 4)
    assert np.allclose(r, [0, np.sqrt(2), 1])
    assert np.allclose(th, [0, 0, np.pi / 4])


def test_start_heading_skips_a_resting_start():
    pts = np.array([[0, 0], [0, 0], [0, 0], [0, 0], [0, 1.0], [0, 2.0]])
    assert start_heading(pts, 2) == pytest.approx(np.pi / 2)
    with pytest.raises(ValueError, match="does not move"):
        start_heading(np.zeros((5, 2)))


def test_arc_length_resample_is_uniform():
    pts = np.array([[0, 0], [1, 0], [1, 3.0]])
    out = arc_length_resample(pts, 5)
    assert np.allclose(np.linalg.norm(np.diff(out, axis=0), axis=1), 1.0)


@pytest.mark.parametrize("align", [PaperAlignment(), ProcrustesAlignment()])
def test_alignment_recovers_exact_similarity(align, demos):
    demo = demos["treble_clef"]
    T = Similarity(2.5, -2.0, np.array([1.0, -3.0]))
    found = align.align(demo, T.apply(demo[:120]))
    assert found.transform.scale == pytest.approx(2.5, rel=1e-6)
    assert np.cos(found.transform.angle - (-2.0)) == pytest.approx(1.0, abs=1e-9)
    assert np.allclose(found.transform.translation, T.translation, atol=1e-6)
    assert found.residual < 1e-6


def test_paper_alignment_falls_back_before_first_checkpoint(demos):
    demo = demos["alpha"]
    found = PaperAlignment(checkpoints=4).align(demo, 3 * demo[:15])
    assert found.info["fallback"] and found.info["checkpoints"] == []
    assert found.transform.scale == pytest.approx(3.0)


def test_procrustes_finds_the_matched_length(demos):
    demo = demos["spiral"]
    found = ProcrustesAlignment().align(demo, 0.3 * demo[:200] @ rotation(1.0).T)
    assert found.matched_length == 200


def test_make_alignment_errors():
    with pytest.raises(ValueError, match="unknown alignment"):
        make_alignment("icp")
    with pytest.raises(ValueError, match="bad parameters"):
        make_alignment({"name": "paper", "wobble": 1})
    with pytest.raises(ValueError, match="checkpoints"):
        make_alignment({"name": "paper", "checkpoints": 0})


def test_batched_procrustes_equals_one_by_one(demos):
    align = ProcrustesAlignment()
    prompt = 2.0 * demos["alpha"][:80] @ rotation(0.4).T
    batch = align.align_many(list(demos.values()), prompt)
    for demo, found in zip(demos.values(), batch):
        single = align.align_many([demo], prompt)[0]
        assert found.matched_length == single.matched_length
        assert found.residual == pytest.approx(single.residual, abs=1e-12)


def test_coarse_to_fine_finds_the_full_search_optimum(demos):
    coarse, full = ProcrustesAlignment(stride=4), ProcrustesAlignment(stride=1)
    for demo in demos.values():
        for k in (30, 77, 150):
            prompt = 0.7 * demo[:k] + np.random.default_rng(k).normal(scale=3e-4, size=(k, 2))
            a, b = coarse.align(demo, prompt), full.align(demo, prompt)
            assert abs(a.matched_length - b.matched_length) <= 1
            assert a.residual <= b.residual * 1.02 + 1e-9


def test_tempo_prior_keeps_prefixes_near_the_prompt_pace(demos):
    demo = demos["spiral"]
    prompt = 1.3 * demo[:120]
    free = ProcrustesAlignment().align(demo, prompt)
    paced = ProcrustesAlignment(pace_range=1.5, pace_weight=0.3).align(demo, prompt)
    assert free.matched_length == paced.matched_length == 120
    assert paced.score == pytest.approx(paced.residual, abs=1e-12)
    # a prompt of 120 samples cannot match a prefix shorter than 80 or longer than 180
    lengths, _ = ProcrustesAlignment().scores(demo, prompt)
    kept = ProcrustesAlignment(pace_range=1.5)._paced(lengths, 120)
    assert kept.min() >= 80 and kept.max() <= 180
    for bad in ({"pace_range": 0.5}, {"pace_range": 0}, {"pace_weight": -1}):
        with pytest.raises(ValueError, match="pace"):
            ProcrustesAlignment(**bad)


def test_tempo_range_finds_the_prefix_of_a_prompt_drawn_twice_as_fast(demos):
    """A shaped prompt drawn twice as fast as the demo: outside the pace range, its prefix
    fits far more than twice as well and wins, and its score counts its residual twice plus
    the penalty at the range's edge."""
    from p2a.bench.tempo import redrawn

    demo = demos["treble_clef"]
    prompt = redrawn(1.3 * demo, 2.0)[:60]            # the first ~120 demo samples, in 60
    narrow_alignment = ProcrustesAlignment(pace_range=1.5, pace_weight=0.3)
    narrow = narrow_alignment.align(demo, prompt)
    wide = ProcrustesAlignment(pace_range=1.5, pace_weight=0.3, tempo_range=4.0)
    found = wide.align(demo, prompt)
    assert narrow.matched_length <= 90 and abs(found.matched_length - 120) <= 2
    assert found.residual < 0.01 and narrow.residual > 5 * found.residual
    assert found.score == pytest.approx(2.0 * found.residual + 0.3 * np.log(1.5) ** 2)
    # the factor is what a length outside the range must beat: a huge one keeps it inside
    strict = ProcrustesAlignment(pace_range=1.5, pace_weight=0.3, tempo_range=4.0,
                                 tempo_factor=1e6).align(demo, prompt)
    assert strict.matched_length == narrow.matched_length
    # within the pace range nothing changes
    same = 1.3 * demo[:120]
    assert wide.align(demo, same).matched_length == 120
    assert wide.align(demo, same).score == narrow_alignment.align(demo, same).score
    for bad in ({"tempo_range": 4.0}, {"pace_range": 2.0, "tempo_range": 1.5},
                {"pace_range": 1.5, "tempo_range": 4.0, "tempo_factor": 0.5}):
        with pytest.raises(ValueError, match="tempo_"):
            ProcrustesAlignment(**bad)


def test_segment_alignment_finds_where_a_mid_skill_prompt_lies(demos):
    from p2a import GeoGP, ProcrustesReplay
    from p2a.metrics import shape_error

    demo = demos["treble_clef"]
    T = Similarity(1.8, -0.7, np.array([0.3, -0.2]))
    prompt = T.apply(demo[90:170])
    seg = ProcrustesAlignment(pace_range=1.5, pace_weight=0.3, segments=True)
    found = seg.align(demo, prompt)
    assert abs(found.matched_start - 90) <= 2 and abs(found.matched_end - 170) <= 2
    assert np.isclose(found.transform.scale, 1.8, rtol=0.02)
    assert found.residual < 0.005
    prefix_only = ProcrustesAlignment(pace_range=1.5, pace_weight=0.3).align(demo, prompt)
    assert prefix_only.matched_start == 0 and prefix_only.residual > 10 * found.residual
    # a start prior keeps a prompt that fits both ways at the demo's start
    assert ProcrustesAlignment(pace_range=1.5, pace_weight=0.3, segments=True,
                               start_penalty=10.0).align(demo, prompt).matched_start == 0
    al = {"name": "procrustes", "pace_range": 1.5, "pace_weight": 0.3, "segments": True}
    pred = GeoGP(alignment=al).fit(demo).predict(prompt)
    assert pred.info["matched_start"] == found.matched_start
    assert shape_error(T.apply(demo[170:]), pred.positions) < 0.01
    rest = ProcrustesReplay(pace_range=1.5, pace_weight=0.3, segments=True).fit(demo).predict(prompt)
    assert shape_error(T.apply(demo[170:]), rest.positions) < 0.01
    with pytest.raises(ValueError, match="start_penalty"):
        ProcrustesAlignment(segments=True, start_penalty=-1.0)


# --------------------------------------------------------------------------- 3-D
def _rot3(seed):
    from scipy.spatial.transform import Rotation

    return Rotation.random(random_state=seed).as_matrix()


def test_similarity_in_3d_inverts_and_composes():
    from p2a.geometry.similarity import Similarity

    A = Similarity(2.0, _rot3(0), [1.0, 2.0, 3.0])
    B = Similarity(0.3, _rot3(1), [-1.0, 0.0, 0.5])
    P = np.random.default_rng(0).normal(size=(5, 3))
    assert np.allclose(A.inverse().apply(A.apply(P)), P, atol=1e-12)
    assert np.allclose(A.compose(B).apply(P), A.apply(B.apply(P)), atol=1e-12)
    assert A.dim == 3 and "rotation" in A.as_dict()
    with pytest.raises(ValueError, match="no single angle"):
        _ = A.angle
    with pytest.raises(ValueError, match="cannot map"):
        A.apply(P[:, :2])
    with pytest.raises(ValueError, match="compose"):
        A.compose(Similarity(1.0, 0.3))


@pytest.mark.parametrize("bad", [np.diag([1.0, 1.0, -1.0]), 2 * np.eye(3), np.eye(4), np.ones((2, 3))])
def test_similarity_refuses_what_is_not_a_rotation(bad):
    from p2a.geometry.similarity import Similarity

    with pytest.raises(ValueError, match="rotation"):
        Similarity(1.0, bad)


def test_planar_similarity_keeps_its_angle_and_accepts_angle_keyword():
    from p2a.geometry.similarity import Similarity

    T = Similarity(scale=1.5, angle=0.8, translation=[0.3, 0.1])
    assert T.angle == 0.8 and T.compose(T).angle == 1.6 and T.inverse().angle == -0.8
    assert np.allclose(Similarity(1.0, T.rotation).angle, 0.8)


def test_procrustes_recovers_a_3d_similarity_exactly():
    t = np.linspace(0, 4 * np.pi, 150)
    demo = np.c_[np.cos(t), np.sin(t), 0.1 * t] * 0.05
    T = Similarity(2.5, _rot3(3), [0.3, -0.2, 1.0])
    a = ProcrustesAlignment().align(demo, T.apply(demo[:70]))
    assert a.matched_length == 70 and a.residual < 1e-9
    assert a.transform.scale == pytest.approx(2.5, rel=1e-9)
    assert np.allclose(a.transform.rotation, T.rotation, atol=1e-9)
    assert np.allclose(a.transform.translation, T.translation, atol=1e-9)


def test_start_frame_turns_with_the_curve_and_handles_a_straight_start():
    from p2a.geometry.paths import start_frame

    t = np.linspace(0, 3, 60)
    curve = np.c_[t, np.sin(t), 0.3 * t ** 2]
    R = _rot3(5)
    assert np.allclose(start_frame(3.0 * curve @ R.T + 1.0), R @ start_frame(curve), atol=1e-12)
    line = np.c_[t, 2 * t, -t]
    F = start_frame(line)
    assert np.allclose(F @ F.T, np.eye(3)) and np.linalg.det(F) == pytest.approx(1.0)
    assert np.allclose(F[:, 0], [1, 2, -1] / np.sqrt(6))


def test_fast_segment_search_finds_the_segment_a_mid_skill_prompt_covers():
    """The coarse pass on 16 points over every 8th start, refining only the best skills, finds
    the exact segment of a moved mid-skill prompt, as the exhaustive search does."""
    t = np.linspace(0, 1, 200)
    demos = [np.c_[t, np.sin(6 * t) * 0.3], np.c_[np.cos(4 * t), np.sin(4 * t)], np.c_[t, t ** 2]]
    prompt = Similarity(1.7, 0.4, [0.2, 0.1]).apply(demos[0][60:120])
    fast = ProcrustesAlignment(segments=True, coarse_points=16, start_stride=8, refine_top=1)
    full = ProcrustesAlignment(segments=True)
    a, b = fast.align_many(demos, prompt), full.align_many(demos, prompt)
    assert (a[0].matched_start, a[0].matched_length) == (60, 60) == (b[0].matched_start, b[0].matched_length)
    assert a[0].residual < 1e-9 and a[0].transform.scale == pytest.approx(1.7, rel=1e-9)
    assert min(x.score for x in a[1:]) > a[0].score      # the others, unrefined, still lose
    assert all(x.score >= y.score - 1e-12 for x, y in zip(a[1:], b[1:]))   # coarse ≥ refined


def test_start_factor_ranks_skills_by_their_own_start_and_continues_from_the_best_segment():
    """A prompt of a wave: skill A's demo begins with it (slightly warped), skill B's demo holds
    it after a lead-in (warped less). Without the prior, B's segment outranks A's start; with
    start_factor 2 a segment counts its residual twice and A ranks first, while B's alignment
    (what a continuation would follow) is the same segment as before."""
    t = np.linspace(0, 1, 120)

    def wave(warp):
        return np.c_[t, 0.3 * np.sin(5 * t) + warp * np.sin(9 * t)]

    arc = np.linspace(0, np.pi, 61)[:-1]
    B = np.vstack([np.c_[np.linspace(-0.6, 0, 61)[:-1], -0.4 * np.sin(arc)], wave(0.012)])
    demos = [wave(0.015), B]
    prompt = Similarity(1.5, 0.3, [0.1, 0.2]).apply(wave(0.0)[:60])
    plain = ProcrustesAlignment(segments=True).align_many(demos, prompt)
    prior = ProcrustesAlignment(segments=True, start_factor=2.0).align_many(demos, prompt)
    assert plain[1].score < plain[0].score and abs(plain[1].matched_start - 60) <= 1
    assert prior[0].score < prior[1].score
    assert prior[0].matched_start == 0 and prior[0].score == pytest.approx(plain[0].score)
    assert (prior[1].matched_start, prior[1].matched_length) == (plain[1].matched_start,
                                                               plain[1].matched_length)
    assert prior[1].residual == plain[1].residual
    assert prior[1].score == pytest.approx(2 * plain[1].residual)
    # the coarse-to-fine search ranks the same way
    fast = ProcrustesAlignment(segments=True, coarse_points=16, start_stride=8, refine_top=1,
                               start_factor=2.0).align_many(demos, prompt)
    assert fast[0].score < fast[1].score
    with pytest.raises(ValueError, match="start_factor"):
        ProcrustesAlignment(segments=True, start_factor=0.5)


@pytest.mark.parametrize("start_factor", [1.0, 2.0])
def test_pruning_by_the_tempo_penalty_leaves_every_segment_search_as_it_was(start_factor,
                                                                           monkeypatch):
    """The coarse segment pass fits only candidates whose tempo penalty could still put them
    among their demo's three best; the alignments equal those of fitting every candidate,
    bit for bit, for moved prompts from anywhere in random splines."""
    from p2a.bench.distractors import distractors

    demos = [d for _, d in distractors(12, seed=7)]
    rng = np.random.default_rng(3)
    settings = dict(pace_range=1.5, pace_weight=3.0, segments=True, coarse_points=16,
                    start_stride=8, refine_top=2, start_factor=start_factor)
    prompts = []
    for i in range(8):
        d = demos[i]
        a = int(rng.integers(0, 120))
        prompts.append(Similarity(rng.uniform(0.5, 2), rng.uniform(-3, 3), rng.normal(size=2))
                       .apply(d[a:a + int(rng.integers(30, 80))]))
    pruned = [ProcrustesAlignment(**settings).align_many(demos, p) for p in prompts]
    monkeypatch.setattr(ProcrustesAlignment, "_pruned",
                        lambda self, coarse, fit, k: (coarse, *fit(coarse)))
    full = [ProcrustesAlignment(**settings).align_many(demos, p) for p in prompts]
    for a, b in zip(pruned, full):
        assert [(x.score, x.residual, x.matched_start, x.matched_length) for x in a] == \
            [(y.score, y.residual, y.matched_start, y.matched_length) for y in b]


@pytest.mark.parametrize("bad", [{"coarse_points": 2}, {"start_stride": 0}, {"refine_top": -1}])
def test_fast_segment_settings_are_checked(bad):
    with pytest.raises(ValueError):
        ProcrustesAlignment(segments=True, **bad)


def test_similarity_pickles_and_copies():
    import copy
    import pickle

    from p2a.geometry.similarity import Similarity

    for T in (Similarity(2.0, 0.3, [1.0, 2.0]), Similarity(0.5, _rot3(2), [0.0, 1.0, 2.0])):
        for back in (pickle.loads(pickle.dumps(T)), copy.deepcopy(T)):
            assert back.scale == T.scale and np.array_equal(back.rotation, T.rotation)
            assert np.array_equal(back.translation, T.translation)
    assert pickle.loads(pickle.dumps(Similarity(1.0, 0.25))).angle == 0.25
