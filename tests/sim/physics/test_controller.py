"""The task-space impedance controller on the simulated Panda."""

import numpy as np
import pytest
import torch
from scipy.spatial.transform import Rotation

from p2a.sim import PANDA_TORQUE_LIMITS, TaskSpaceImpedance, orientation_error
from p2a.sim.physics.reference import PathReference


def _random_state(world, seed=0):
    rng = np.random.default_rng(seed)
    r = world.robot
    q = r.q_home + rng.normal(0, 0.15, 7)
    dq = rng.normal(0, 0.3, 7)
    world.sim.reset_joints(r.body, r.joints, list(q) + [0.01, 0.01], list(dq) + [0, 0])
    r.model()
    return r.model()


def test_jacobian_matches_link_velocity(world):
    """PyBullet's Jacobian point convention: J q̇ equals the pen tip's finite-difference velocity."""
    r = world.robot
    q = r.q_home + 0.1
    dq = np.linspace(-0.3, 0.3, 7)
    eps = 2e-3  # link poses come back as float32: keep the step large
    p_plus = r.forward_kinematics(q + eps * dq)[0]
    p_minus = r.forward_kinematics(q - eps * dq)[0]
    world.sim.reset_joints(r.body, r.joints, list(q) + [0.01, 0.01])
    m = r.model()
    np.testing.assert_allclose(m.J[:3] @ dq, (p_plus - p_minus) / (2 * eps), atol=5e-5)
    np.testing.assert_allclose(m.p, r.forward_kinematics(q)[0], atol=1e-7)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_orientation_error_matches_scipy(seed):
    rng = np.random.default_rng(seed)
    R_d = Rotation.random(random_state=seed).as_matrix()
    rotvec = rng.normal(size=3)
    rotvec *= rng.uniform(0.05, 2.5) / np.linalg.norm(rotvec)
    R = R_d @ Rotation.from_rotvec(rotvec).as_matrix()
    phi = orientation_error(torch.from_numpy(R), torch.from_numpy(R_d)).numpy()
    # independent: R_dᵀR = Rot(u, θ) ⇒ ½(R_dᵀR − RᵀR_d)^∨ = sin θ · u
    rv = Rotation.from_matrix(R_d.T @ R).as_rotvec()
    theta = np.linalg.norm(rv)
    np.testing.assert_allclose(phi, np.sin(theta) * rv / theta, atol=1e-12)


@pytest.mark.parametrize("backend", ["torch", "numpy"])
def test_fast_law_equals_literal_law(world, backend):
    m = _random_state(world)
    R_d = Rotation.from_rotvec([0.05, -0.1, 0.02]).as_matrix() @ m.R
    ctrl = TaskSpaceImpedance(q0=world.robot.q_home + 0.05, torque_limits=np.full(7, 1e9),
                              backend=backend, K_null=7.0, D_null=0.5)
    args = (m, m.p + [0.01, -0.02, 0.005], R_d, np.array([0.05, 0.0, 0.01]), np.array([0.2, -0.1, 0]))
    literal = ctrl.terms(*args).tau.numpy()
    np.testing.assert_allclose(ctrl.torque(*args), literal, rtol=1e-10, atol=1e-10)
    # the literal terms are the paper's: N = I − Jᵀ J#ᵀ, J# = M⁻¹ Jᵀ Λ, Λ = (J M⁻¹ Jᵀ)⁻¹
    t = ctrl.terms(*args)
    M, J = torch.from_numpy(m.M), torch.from_numpy(m.J)
    Lam = torch.linalg.inv(J @ torch.linalg.inv(M) @ J.mT)
    torch.testing.assert_close(t.Lambda, Lam)
    torch.testing.assert_close(J @ t.J_sharp, torch.eye(6, dtype=torch.float64))


def test_null_space_torque_does_not_move_task_frame(world):
    m = _random_state(world, seed=3)
    t = world.ctrl.terms(m, m.p, m.R)
    M, J = torch.from_numpy(m.M), torch.from_numpy(m.J)
    tau0 = torch.from_numpy(np.random.default_rng(0).normal(0, 5.0, 7))
    # task acceleration caused by N τ0 (dynamically consistent: J M⁻¹ N = 0)
    acc = J @ torch.linalg.solve(M, t.N @ tau0)
    assert float(acc.abs().max()) < 1e-9 * float(tau0.abs().max())
    # and in simulation: gravity compensation + a strong null-space torque moves the joints
    # but not the pen
    r = world.robot
    r.reset()                     # home posture, at rest; M and J evaluated afresh
    p0 = r.model().p
    for _ in range(200):
        m = r.model()
        tt = world.ctrl.terms(m, p0, m.R)
        kick = torch.tensor([3.0, 0, 3.0, 0, 0, 0, 0], dtype=torch.float64)
        N = tt.N.numpy()
        # the law's task part with zero stiffness = J#ᵀh compensation only, plus N τ0
        tau = m.J.T @ (tt.J_sharp.T.numpy() @ m.h - tt.Lambda.numpy() @ m.Jdot_dq) + N @ kick.numpy()
        r.apply(tau)
        world.sim.step()
    m = r.model()
    assert np.abs(m.q - r.q_home).max() > 0.02
    assert np.linalg.norm(m.p - p0) < 5e-4


def test_regulation_holds_within_1mm(world):
    world.place([0.0, 0.0])
    target = world.desired + [0.01, -0.01, 0.0]
    world.ctrl.reset_stats()
    for _ in range(1200):
        world.step(target)
    assert np.linalg.norm(world.pen_board() - target) < 1e-3
    for _ in range(500):  # and it stays there
        world.step(target)
        assert np.linalg.norm(world.pen_board() - target) < 1e-3
    assert world.ctrl.max_ratio < 1.0


def test_circle_tracking_within_goal(world):
    world.place([0.04, 0.0])
    th = np.linspace(0, 2 * np.pi, 41)
    knots = np.column_stack([0.04 * np.cos(th), 0.04 * np.sin(th), np.zeros_like(th)])
    ref = PathReference(knots, dt=0.05, ramp=0.2, t0=world.t)    # 8 cm circle in ~2 s
    world.ctrl.reset_stats()
    err = world.follow(ref, "auto", settle=0.0, track=True)
    rms_mm = np.sqrt(np.mean(err ** 2)) * 1e3
    assert rms_mm < 2.0
    assert world.ctrl.max_ratio < 1.0
    assert len(world.ink.points("auto")) > 100


def test_torque_limits_are_respected_and_reported(world):
    world.place([0.0, 0.0])
    world.ctrl.reset_stats()
    far = world.board.to_world([[0.25, 0.15, 0.2]])[0]
    sent = []
    for _ in range(50):
        m = world.robot.model()
        tau = world.ctrl.torque(m, far, world.R_d)
        sent.append(tau)
        world.robot.apply(tau)
        world.sim.step()
    sent = np.array(sent)
    assert world.ctrl.saturated_steps > 0 and world.ctrl.max_ratio > 1.0
    assert np.all(np.abs(sent) <= PANDA_TORQUE_LIMITS + 1e-9)


def test_the_controller_defaults_are_the_worlds():
    """One set of gains, written once (GAINS): TaskSpaceImpedance's defaults and
    WorldConfig's are it (they had drifted to 1.0 vs 2.0 N·m·s/rad of rotational damping),
    and conf/sim/panda.yaml restates none of them."""
    import inspect
    from pathlib import Path

    from omegaconf import OmegaConf

    from p2a.sim.physics.controller import TaskSpaceImpedance
    from p2a.sim.physics.world import WorldConfig
    from p2a.sim.physics.world_config import GAINS

    sig = inspect.signature(TaskSpaceImpedance.__init__).parameters
    world = WorldConfig().controller
    yaml = OmegaConf.load(Path(__file__).resolve().parents[3] / "conf" / "sim" / "panda.yaml")
    assert "controller" not in yaml
    for key in ("K", "D", "K_null", "D_null", "backend"):
        default = sig[key].default
        default = list(default) if isinstance(default, tuple) else default
        assert world[key] == default, key
        assert sig[key].default is GAINS[key], key


def test_mass_matrix_and_jacobian_evaluated_every_k_steps(world):
    """model_every = 4: M and J are evaluated at one step in four and shared in between; the
    state, h and the pen pose are read every step."""
    from p2a.sim import Panda

    r = Panda(world.sim, model_every=4)
    rng = np.random.default_rng(5)
    models = []
    for _ in range(8):
        world.sim.reset_joints(r.body, r.joints, list(r.q_home + rng.normal(0, 0.1, 7)) + [0.01] * 2)
        models.append(r.model())
    assert r.model_evaluations == 2                     # calls 1 and 5
    for i in (1, 2, 3):
        assert models[i].M is models[0].M and models[i].J is models[0].J
    assert models[4].M is not models[0].M
    exact = world.robot                                 # model_every = 1: every call evaluates
    for i in (3, 4):
        q9 = list(models[i].q) + [0.01] * 2
        world.sim.reset_joints(exact.body, exact.joints, q9)
        e = exact.model()
        np.testing.assert_allclose(models[i].q, e.q)
        np.testing.assert_allclose(models[i].h, e.h, atol=1e-12)
        np.testing.assert_allclose(models[i].p, e.p, atol=1e-12)
        same = np.allclose(models[i].J, e.J, atol=1e-9)
        assert same == (i == 4)                         # the stale J differs; the fresh one is exact


def test_a_joint_moving_past_the_tolerance_forces_an_evaluation(world):
    from p2a.sim import Panda

    r = Panda(world.sim, model_every=100, model_tolerance=0.01)
    r.model()
    q = r.q_home.copy()
    for dq, evaluated in ((0.005, False), (0.009, False), (0.02, True)):
        q[2] = r.q_home[2] + dq
        world.sim.reset_joints(r.body, r.joints, list(q) + [0.01] * 2)
        before = r.model_evaluations
        r.model()
        assert (r.model_evaluations > before) == evaluated, dq
    with pytest.raises(ValueError, match="model_every"):
        Panda(world.sim, model_every=0)
    with pytest.raises(ValueError, match="model_tolerance"):
        Panda(world.sim, model_tolerance=-1.0)


@pytest.mark.parametrize("backend", ["torch", "numpy"])
def test_gain_matrix_rebuilt_only_for_new_model_or_gains(world, backend):
    """τ = B z: B is rebuilt when M or J change (new arrays) or the gains change, and the
    torque equals the literal law for the snapshot given, stale or not."""
    import dataclasses

    ctrl = TaskSpaceImpedance(q0=world.robot.q_home, torque_limits=np.full(7, 1e9), backend=backend)
    m = _random_state(world, seed=4)
    target = m.p + [0.01, 0.0, -0.01]
    ctrl.torque(m, target, m.R)
    moved = dataclasses.replace(m, q=m.q + 0.01, dq=m.dq * 0.5, h=m.h + 0.1)   # same M, J
    np.testing.assert_allclose(ctrl.torque(moved, target, m.R), ctrl.terms(moved, target, m.R).tau,
                               rtol=1e-10, atol=1e-10)
    assert ctrl.rebuilds == 1
    other = dataclasses.replace(m, M=m.M * 1.1)
    np.testing.assert_allclose(ctrl.torque(other, target, m.R), ctrl.terms(other, target, m.R).tau,
                               rtol=1e-10, atol=1e-10)
    assert ctrl.rebuilds == 2
    ctrl.set_gains([900.0] * 3 + [30.0] * 3, [60.0] * 3 + [1.5] * 3)
    np.testing.assert_allclose(ctrl.torque(other, target, m.R), ctrl.terms(other, target, m.R).tau,
                               rtol=1e-10, atol=1e-10)
    assert ctrl.rebuilds == 3


def test_reusing_the_model_between_evaluations_keeps_the_tracking():
    """The world's default (M and J every 50 steps or 2 mrad) tracks an 8 cm circle within
    3 % (RMS) of evaluating them every step, with the same torque margin."""
    from p2a.sim.physics.world import World, WorldConfig

    rms, ratio = {}, {}
    for every in (1, WorldConfig().robot["model_every"]):
        w = World(WorldConfig(robot={**WorldConfig().robot, "model_every": every}))
        try:
            w.place([0.04, 0.0])
            th = np.linspace(0, 2 * np.pi, 41)
            knots = np.column_stack([0.04 * np.cos(th), 0.04 * np.sin(th), np.zeros_like(th)])
            w.ctrl.reset_stats()
            err = w.follow(PathReference(knots, dt=0.05, ramp=0.2, t0=w.t), "auto", settle=0.0,
                           track=True)
            rms[every], ratio[every] = np.sqrt(np.mean(err ** 2)), w.ctrl.max_ratio
            evaluated = w.robot.model_evaluations / w.steps
        finally:
            w.close()
    assert evaluated < 0.2                                   # the default did reuse M and J
    assert abs(rms[every] - rms[1]) < 0.03 * rms[1]
    assert abs(ratio[every] - ratio[1]) < 0.03 * ratio[1]
