"""Board geometry, ink, references and the adapter boundary."""

import pathlib

import numpy as np

from p2a.sim.physics.reference import PathReference
from p2a.sim.physics.whiteboard import Ink, Whiteboard, distance_to_polyline


def test_board_frame_round_trip_and_clipping():
    b = Whiteboard(centre=(0.5, 0.1, 0.2), size=(0.4, 0.3), margin=0.02)
    uvh = np.array([[0.05, -0.03, 0.01], [0.0, 0.0, 0.0]])
    np.testing.assert_allclose(b.to_board(b.to_world(uvh)), uvh, atol=1e-12)
    uv, n = b.clip([[0.5, 0.0], [0.0, 0.0], [-0.19, 0.2]])
    assert n == 2
    assert np.all(b.in_workspace(uv))
    np.testing.assert_allclose(uv[0], [0.18, 0.0])


def test_ink_only_while_touching():
    b = Whiteboard()
    ink = Ink(b, spacing=1e-4)
    for u in np.linspace(0, 0.01, 11):
        ink.record(b.to_world([[u, 0.0, 0.0]])[0], "prompt")
    ink.record(b.to_world([[0.02, 0.0, 0.01]])[0], "prompt")   # lifted: no ink
    ink.record(b.to_world([[0.03, 0.0, 0.0]])[0], "prompt")    # down again: new stroke
    assert len(ink.strokes("prompt")) == 2
    assert len(ink.points("prompt")) == 12


def test_distance_to_polyline():
    line = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]
    d = distance_to_polyline([[0.5, 0.2], [2.0, 0.5], [-1.0, 0.0]], line)
    np.testing.assert_allclose(d, [0.2, 1.0, 1.0])


def test_reference_is_smooth_and_consistent():
    th = np.linspace(0, np.pi, 30)
    ref = PathReference(np.column_stack([np.cos(th), np.sin(th)]) * 0.05, dt=0.05, ramp=0.3)
    t = np.arange(0.0, ref.duration + 0.2, 1e-3)
    p, v, a = ref.sample(t)
    np.testing.assert_allclose(np.diff(p, axis=0) / 1e-3, v[:-1], atol=2e-3)
    np.testing.assert_allclose(v[0], 0.0, atol=1e-12)
    np.testing.assert_allclose(v[-1], 0.0, atol=1e-12)
    np.testing.assert_allclose(p[-1], [-0.05, 0.0], atol=1e-12)
    assert np.abs(np.diff(p, axis=0)).max() <= 1e-3 * np.abs(v).max() * 1.01  # no jumps


def test_only_the_adapter_imports_pybullet():
    root = pathlib.Path(__file__).resolve().parents[3]
    offenders = []
    for f in list((root / "p2a").rglob("*.py")) + [root / "experiments" / "takeover.py"]:
        if f.name == "pybullet_adapter.py":
            continue
        text = f.read_text()
        if "import pybullet" in text or "from pybullet" in text:
            offenders.append(str(f.relative_to(root)))
    assert offenders == []
