import numpy as np
import pytest

from p2a.bench.cases import make_cases
from p2a.datasets.lasa import load_shape
from p2a.predictors.dmp import DMPPeer


def test_dmp_reproduces_its_demo_from_mid_motion():
    demo = load_shape("GShape")[0]
    pred = DMPPeer().fit(demo).predict(demo[:60], goal=demo[-1])
    assert pred.positions.shape == (len(demo) - 60, 2)
    assert np.abs(pred.positions - demo[60:]).max() < 0.01       # < 1 cm on a 20 cm shape
    assert np.linalg.norm(pred.positions[-1] - demo[-1]) < 2e-3


@pytest.mark.parametrize("phase", ["time", "arclength"])
def test_dmp_reaches_the_oracle_goal_of_a_moved_target(phase):
    demo = load_shape("Angle")[0]
    model = DMPPeer(phase=phase).fit(demo)
    for case in make_cases(["Angle"], fractions=[0.3], jitter=[0.0], max_targets=2):
        pred = model.predict(case.prompt, goal=case.goal)
        assert pred.info["oracle_goal"] is True
        assert np.linalg.norm(pred.positions[-1] - case.goal) < 0.05 * case.scale
        assert len(model.predict(case.prompt, max_steps=7, goal=case.goal).positions) == 7


def test_dmp_bad_input():
    demo = load_shape("Angle")[0]
    with pytest.raises(ValueError, match="not fitted"):
        DMPPeer().predict(demo[:20], goal=demo[-1])
    m = DMPPeer().fit(demo)
    with pytest.raises(ValueError, match="goal"):
        m.predict(demo[:20])
    with pytest.raises(ValueError, match="shape"):
        m.predict(demo[:20, 0], goal=demo[-1])
    with pytest.raises(ValueError, match="NaN"):
        m.predict(np.full((20, 2), np.nan), goal=demo[-1])
    with pytest.raises(ValueError, match="phase"):
        DMPPeer(phase="bogus")
