from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from scipy.spatial.transform import Rotation

from p2a import ProcrustesReplay
from p2a.bench.cases import make_cases
from p2a.bench.method import Method
from p2a.bench.peers import peer_rows, peer_table, single_shapes
from p2a.datasets.lasa import load_shape
from p2a.geometry.similarity import Similarity
from p2a.metrics import shape_error
from p2a.predictors.base import REPLAY_SETTINGS, as_renditions
from p2a.predictors.multi_reference_replay import MultiReferenceReplay
from p2a.predictors.promp import ProMPPeer

CONF = Path(__file__).resolve().parents[2] / "conf" / "model"


def _entry(name) -> dict:
    """The method entry the benchmark composes from conf/model/<name> (its schemas' defaults
    filled in)."""
    import experiments.benchmark  # noqa: F401  (registers the benchmark's schemas)

    with initialize_config_dir(config_dir=str(CONF.parent), version_base=None):
        cfg = compose("benchmark", overrides=[f"model={Path(name).stem}"])
    return OmegaConf.to_container(cfg.model, resolve=True)


def _model_node(name):
    return _entry(name)["model"]


def test_replay_settings_are_the_replay_peers():
    node = {k: v for k, v in _model_node("procrustes_replay.yaml").items() if k != "_target_"}
    assert node == REPLAY_SETTINGS


def test_one_rendition_replays_exactly_as_procrustes_replay():
    demo = load_shape("GShape")[0]
    ref = ProcrustesReplay(**REPLAY_SETTINGS).fit(demo)
    for model in (MultiReferenceReplay().fit(demo), MultiReferenceReplay().fit([demo])):
        for case in make_cases(["GShape"], fractions=[0.3, 0.5], jitter=[0.0, 0.0005],
                               max_targets=3):
            for steps in (None, 9):
                a, b = ref.predict(case.prompt, max_steps=steps), model.predict(case.prompt, steps)
                assert np.array_equal(a.positions, b.positions)
                assert np.array_equal(a.std, b.std) and a.stop_reason == b.stop_reason
                assert a.transform.as_dict() == b.transform.as_dict()
                assert np.array_equal(a.tube(0.95), b.tube(0.95))
                assert b.info["rendition"] == 0


def test_multi_reference_replay_picks_the_rendition_that_fits():
    shapes = ["GShape", "Angle", "Sshape"]
    model = MultiReferenceReplay().fit([load_shape(s)[0] for s in shapes])
    for i, s in enumerate(shapes):
        for case in make_cases([s], fractions=[0.5], jitter=[0.0], max_targets=2):
            pred = model.predict(case.prompt)
            assert pred.info["rendition"] == i and len(pred.info["scores"]) == 3
            assert shape_error(case.truth, pred.positions) < 0.15


def _moved(dim):
    if dim == 2:
        return Similarity(1.7, 2.3, [0.3, -0.8])
    return Similarity(0.6, Rotation.from_rotvec([0.3, -1.2, 2.0]).as_matrix(), [0.3, -0.8, 0.1])


@pytest.mark.parametrize("surface", [None, "sphere"])
@pytest.mark.parametrize("peer, tol", [(MultiReferenceReplay, 1e-6), (ProMPPeer, 1e-5)])
def test_peers_are_equivariant(peer, tol, surface):
    """predict(M prompt) == M predict(prompt), to ``tol`` of the prediction's size (measured:
    ~1e-15 for both; the ProMP's conditioning solves small linear systems, hence its looser
    bound). The ProMP's std is per coordinate, so only its norm per step is invariant."""
    demos = load_shape("GShape", surface=surface)
    model = peer().fit(demos[:3])
    M = _moved(demos[0].shape[1])
    for j in (3, 5):
        prompt = demos[j][:90]
        a, b = model.predict(prompt), model.predict(M.apply(prompt))
        moved = M.apply(a.positions)
        size = float(np.ptp(moved, axis=0).max())
        assert b.positions.shape == a.positions.shape and a.steps > 10
        assert np.abs(b.positions - moved).max() < tol * size
        assert np.allclose(np.linalg.norm(b.std, axis=1), M.scale * np.linalg.norm(a.std, axis=1),
                           rtol=1e-6, atol=tol * size)
        assert b.info.get("rendition", 0) == a.info.get("rendition", 0)


def test_promp_with_one_rendition_completes_it():
    """K = 1: the covariance is the isotropic prior; the conditioned mean follows the rendition."""
    demo = load_shape("Sshape")[0]
    model = ProMPPeer().fit(demo)
    pred = model.predict(demo[:80])
    assert pred.info["renditions"] == 1 and pred.stop_reason == "converged"
    assert shape_error(demo[80:], pred.positions) < 0.01
    assert abs(pred.steps - (len(demo) - 80)) <= 0.25 * (len(demo) - 80)
    assert np.all(np.isfinite(pred.std)) and np.all(pred.std > 0)
    assert model.predict(demo[:80], max_steps=7).steps == 7
    assert model.predict(demo[:80], max_steps=7).stop_reason == "max_steps"


def test_promp_on_lasa_gshape_with_three_renditions():
    """Prompts from demos 3-6 (other demonstrations, moved), f = 0.5: measured median 0.0635 (the
    one-rendition replay on the same cases: 0.0677). The bound leaves ~25 % for platform
    noise; a ProMP that ignored its prompt's similarity or phase would be far above it."""
    demos = load_shape("GShape")
    promp, replay = ProMPPeer().fit(demos[:3]), MultiReferenceReplay().fit(demos[0])
    errs, base = [], []
    for case in make_cases(["GShape"], fractions=[0.5], jitter=[0.0]):
        if case.demo >= 3:
            errs.append(shape_error(case.truth, promp.predict(case.prompt).positions))
            base.append(shape_error(case.truth, replay.predict(case.prompt).positions))
    assert len(errs) == 4 and np.all(np.isfinite(errs))
    assert np.median(errs) < 0.08
    assert np.median(errs) < 1.1 * np.median(base)


@pytest.mark.parametrize("peer", [MultiReferenceReplay, ProMPPeer])
def test_bad_renditions_raise_naming_the_rendition(peer):
    good = load_shape("Angle")[0]
    with pytest.raises(ValueError, match=r"rendition 1 must have shape \(T, 2\)"):
        peer().fit([good, np.c_[good, good[:, :1]]])
    bad = good.copy()
    bad[5, 1] = np.nan
    with pytest.raises(ValueError, match="rendition 2 contains NaN"):
        peer().fit([good, good, bad])
    with pytest.raises(ValueError, match="rendition 1 has 1 sample,"):
        peer().fit([good, good[:1]])
    with pytest.raises(ValueError, match="rendition 0 does not move"):
        peer().fit([np.zeros((10, 2)), good])
    with pytest.raises(ValueError, match="no renditions"):
        peer().fit([])
    with pytest.raises(ValueError, match="not fitted"):
        peer().predict(good[:30])
    model = peer().fit([good, good * 2])
    with pytest.raises(ValueError, match="prompt"):
        model.predict(np.c_[good[:30], good[:30, :1]])
    with pytest.raises(ValueError, match="NaN"):
        model.predict(np.full((30, 2), np.nan))


def test_as_renditions_reads_one_list_of_points_as_one_rendition():
    assert [r.shape for r in as_renditions([[0, 0], [1, 0], [2, 1]])] == [(3, 2)]
    assert len(as_renditions(np.zeros((2, 5, 3)) + np.arange(5)[:, None])) == 2


@pytest.mark.parametrize("entry, cls", [("promp.yaml", ProMPPeer),
                                        ("multi_reference_replay.yaml", MultiReferenceReplay)])
def test_model_entries_build_the_python_defaults(entry, cls):
    cfg = _entry(entry)
    method = Method(cfg["name"], cfg["model"], cfg["label"], cfg.get("horizon", "model"))
    model = method.make()
    assert type(model) is cls and vars(model).keys() == vars(cls()).keys()
    if cls is ProMPPeer:
        for key, value in cfg["model"].items():
            if key != "_target_":
                assert getattr(model, key) == getattr(cls(), key) == value
    case = make_cases(["Angle"], fractions=[0.5], jitter=[0.0], max_targets=1)[0]
    assert model.fit(case.reference_demo).predict(case.prompt).steps > 0  # the benchmark's call


def test_peer_rows_and_table():
    assert [len(v) for v in single_shapes().values()] == [13, 13]
    rows = peer_rows(["Angle"], ks=(1, 2), fractions=(0.5,))
    assert len(rows) == 2 * 2 * 4 and not any(r["error"] for r in rows)
    assert sorted({r["demo"] for r in rows}) == [3, 4, 5, 6]
    table = peer_table(rows)
    assert [(t["peer"], t["K"], t["n"]) for t in table] == [
        ("multi_replay", 1, 4), ("multi_replay", 2, 4), ("promp", 1, 4), ("promp", 2, 4)]
    assert all(0 < t["median"] <= t["p90"] < 0.2 for t in table)
