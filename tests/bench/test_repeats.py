import numpy as np

from p2a.bench.repeats import repeat_cases
from p2a.geometry.paths import path_length


def test_repeat_cases_are_moved_jittered_prefixes_of_the_demo_itself():
    t = np.linspace(0, 3, 120)
    demo = np.c_[t, np.sin(t)] * 0.05
    cases = repeat_cases([("wave", demo)], fractions=[0.3, 0.6], jitter_steps=[0.0, 0.5], seed=3)
    assert len(cases) == 4
    clean = [c for c in cases if c.jitter == 0.0]
    for c in clean:
        assert np.allclose(np.vstack([c.prompt, c.truth]), c.target)
        assert c.reference_demo is demo or np.array_equal(c.reference_demo, demo)
        # the target is the demo under one similarity: distances scale by one factor
        ratio = path_length(c.target) / path_length(demo)
        assert np.isclose(ratio, c.scale)
    noisy = [c for c in cases if c.jitter > 0]
    step = path_length(noisy[0].target) / (len(demo) - 1)
    assert np.isclose(noisy[0].jitter, 0.5 * step)
    dev = np.linalg.norm(noisy[0].prompt - noisy[0].target[:len(noisy[0].prompt)], axis=1)
    assert 0.2 * step < np.median(dev) < 2 * step
    # the same seed gives the same cases
    again = repeat_cases([("wave", demo)], fractions=[0.3], jitter_steps=[0.5], seed=3)[0]
    assert np.array_equal(again.prompt, [c for c in cases if c.fraction == 0.3 and c.jitter > 0][0].prompt)


def test_warped_repeats_bend_the_whole_demo_smoothly_by_the_asked_amount():
    t = np.linspace(0, 3, 150)
    demo = np.c_[t, np.sin(2 * t)] * 0.05
    diag = np.linalg.norm(np.ptp(demo, axis=0))
    flat, warped = repeat_cases([("wave", demo)], [0.5], [0.0], seed=1, warps=[0.0, 0.02])
    assert flat.case_id.endswith("w0/f0.5/j0") and "/w0.02/" in warped.case_id
    offset = np.linalg.norm(warped.target - flat.target, axis=1) / flat.scale
    # the largest offset per axis is the amplitude, so its norm lies within [A, √2·A]
    assert 0.02 * diag * (1 - 1e-9) <= offset.max() <= np.sqrt(2) * 0.02 * diag
    # smooth: the offset changes little from one sample to the next
    assert np.max(np.abs(np.diff(offset))) < 0.1 * offset.max()
    # the truth is the warped continuation
    assert np.allclose(np.vstack([warped.prompt, warped.truth]), warped.target)


def test_rendition_repeats_are_k_differently_moved_and_warped_repeats_and_one_more_as_prompt():
    from p2a.bench.repeats import rendition_repeat_cases

    t = np.linspace(0, 3, 150)
    demo = np.c_[t, np.sin(2 * t)] * 0.05
    pairs = rendition_repeat_cases([("wave", demo)], 3, [0.3, 0.5], [0.0, 0.1], seed=2)
    assert len(pairs) == 4 and all(len(r) == 3 and r is pairs[0][0] for r, _ in pairs)
    renditions, case = pairs[0]
    assert case.case_id == "wave/repeat/k3/f0.3/j0" and np.allclose(np.vstack([case.prompt, case.truth]),
                                                                   case.target)
    diag = np.linalg.norm(np.ptp(demo, axis=0))
    u = demo[:, 0] + 1j * demo[:, 1]
    u = u - u.mean()
    for r in renditions + [case.target]:
        # each is the demo moved by some similarity (fitted in closed form) and warped by up
        # to √2 × 2 % of its diagonal
        z = r[:, 0] + 1j * r[:, 1]
        z = z - z.mean()
        a = np.vdot(u, z) / np.vdot(u, u)
        assert 0.5 * 0.9 < abs(a) < 2.0 * 1.1 and r.shape == demo.shape
        assert 0 < np.max(np.abs(z / a - u)) < 2 * np.sqrt(2) * 0.02 * diag
    # no two repeats are alike
    starts = [tuple(np.round(r[0], 9)) for r in renditions + [case.target]]
    assert len(set(starts)) == 4
    noisy = [c for _, c in pairs if c.jitter > 0][0]
    assert not np.allclose(noisy.prompt, noisy.target[:len(noisy.prompt)])
    again = rendition_repeat_cases([("wave", demo)], 3, [0.3], [0.0], seed=2)[0]
    assert all(np.array_equal(a, b) for a, b in zip(again[0], renditions))
    assert not np.array_equal(rendition_repeat_cases([("wave", demo)], 2, [0.3], [0.0], seed=2)[0][0][0],
                              renditions[0])          # another K, other repeats
