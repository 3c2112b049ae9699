"""A person's own stroke file as the takeover's demonstration (scenario.demo=PATH)."""

import numpy as np
import pytest

from p2a.sim.scenarios.registry import run_passive
from p2a.sim.takeover.settings import SettingError, demo_name
from p2a.sim.takeover.setup import MAX_STEP, WORD_WIDTH, board_demo, file_demo

PX = 0.00025   # m per tablet pixel


def _tablet_csv(path, speed: float, seed: int = 0):
    """A cursive 'l', 14 cm tall, drawn at ``speed`` m/s as a tablet records it: pixels, y down,
    about 100 Hz with irregular spacing and one repeated timestamp."""
    u = np.linspace(0.0, 1.0, 4000)
    pts = np.c_[0.03 * np.sin(2 * np.pi * u) + 0.06 * u, 0.14 * np.sin(np.pi * u) ** 1.5]
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))]
    rng = np.random.default_rng(seed)
    t = np.r_[0.0, np.cumsum(rng.uniform(0.006, 0.014, int(s[-1] / speed * 100)))]
    t = t[t <= s[-1] / speed]
    xy = np.stack([np.interp(t * speed, s, pts[:, j]) for j in range(2)], axis=1) / PX * [1, -1]
    t[len(t) // 3] = t[len(t) // 3 - 1]
    np.savetxt(path, np.c_[t, xy], delimiter=",", header="t,x,y", comments="", fmt="%.6f")
    return path, s[-1] / speed


def test_a_stroke_file_is_scaled_onto_the_board_and_sampled_at_the_scenario_rate(tmp_path):
    path, duration = _tablet_csv(tmp_path / "l.csv", speed=0.04)
    assert demo_name(str(path)) is None
    with pytest.warns(UserWarning, match="dropped 1"):          # the repeated timestamp
        demo = file_demo(path, 0.05)
    assert abs(len(demo) - duration / 0.05) <= 2
    assert np.ptp(demo, axis=0).max() == pytest.approx(WORD_WIDTH)   # pixels -> a 14 cm letter
    step = np.median(np.linalg.norm(np.diff(demo, axis=0), axis=1))
    assert step == pytest.approx(0.04 * 0.05, rel=0.05)        # its pen speed kept
    assert np.allclose(board_demo("s", 0.05), board_demo("s"))   # bundled demos as they were


def test_a_file_the_takeover_cannot_draw_is_refused_naming_what_would_do(tmp_path):
    fast, _ = _tablet_csv(tmp_path / "fast.csv", speed=0.12)
    advice = r"6.0 mm a sample .* at most 2.2 mm; sample faster \(scenario.sample_dt=0.01\)"
    with pytest.raises(ValueError, match=advice):
        file_demo(fast, 0.05)
    assert np.median(np.linalg.norm(np.diff(file_demo(fast, 0.01), axis=0), axis=1)) <= MAX_STEP
    with pytest.raises(SettingError, match=r"^scenario.demo=.*fast.csv the pen moves"):
        run_passive({"demo": str(fast)})
    short = tmp_path / "short.csv"
    np.savetxt(short, [[0.0, 0, 0], [0.1, 100, 0], [0.2, 200, 50], [0.3, 300, 0]], delimiter=",",
               header="t,x,y", comments="")
    with pytest.raises(ValueError, match=r"7 samples at scenario.sample_dt=0.05 s, a skill needs 15"):
        file_demo(short, 0.05)
    assert "names no file" in demo_name(str(tmp_path / "missing.csv"))
    assert "is not a bundled demo" in demo_name("no_such_demo")


def test_the_passive_takeover_draws_a_persons_stroke_file(tmp_path):
    path, _ = _tablet_csv(tmp_path / "l.csv", speed=0.04)
    with pytest.warns(UserWarning, match="dropped 1"):
        r = run_passive({"demo": str(path), "draw_demo": False, "truncate": 12})
    m = r.metrics
    assert m["outcome"] == "held" and m["stop_reason"] == "truncated" and m["prompt_samples"] > 20
    assert m["demo"] == str(path)


def test_the_active_takeover_takes_a_library_checkpoint_of_a_persons_own_skills(tmp_path):
    """scenario.checkpoint: a saved library whose skills are no bundled demos; its skills are
    placed in a row when scenario.library names none of them, and the operator's is found."""
    from p2a import SkillLibrary
    from p2a.sim.scenarios.registry import run_active

    path, _ = _tablet_csv(tmp_path / "l.csv", speed=0.04)
    with pytest.warns(UserWarning, match="dropped 1"):
        stroke = file_demo(path, 0.05)
    t = np.linspace(0.0, 1.6 * np.pi, 120)
    lib = SkillLibrary()
    lib.add("my_l", stroke)
    lib.add("my_c", np.c_[0.05 * np.cos(t + 0.5), 0.05 * np.sin(t + 0.5)])
    lib.save(tmp_path / "mine.pt")
    r = run_active({"checkpoint": str(tmp_path / "mine.pt"), "skill": "my_c", "truncate": 12})
    m = r.metrics
    assert m["skill"] == "my_c" and m["stop_reason"] == "truncated", m["reason"]
    assert set(r.demos) == {"my_l", "my_c"}
    with pytest.raises(SettingError, match="scenario.skill=my_x is not in the checkpoint's library"):
        run_active({"checkpoint": str(tmp_path / "mine.pt"), "skill": "my_x"})
