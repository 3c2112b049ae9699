"""The world's settings (the ``sim`` config group), apart from the world itself so that
checking them needs neither PyBullet nor torch."""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["WorldConfig", "GAINS"]

#: The task-space impedance gains, written once: :class:`WorldConfig`'s ``controller`` default
#: and :class:`~p2a.sim.physics.controller.TaskSpaceImpedance`'s defaults are both these.
#: K: N/m x3, N·m/rad x3; D: N·s/m x3, N·m·s/rad x3 (rotational damping much above ~2
#: N·m·s/rad is unstable at 1 kHz); backend: torch (the law as specified) | numpy (the same
#: law, for speed comparison).
GAINS = dict(K=(1500.0, 1500.0, 1500.0, 40.0, 40.0, 40.0), D=(80.0, 80.0, 80.0, 2.0, 2.0, 2.0),
             K_null=10.0, D_null=1.0, backend="torch")


@dataclass
class WorldConfig:
    """World settings (the ``sim`` config group); every field has a working default.
    :meth:`from_config` merges overrides into the defaults (nested dicts key by key) and
    names unknown keys.

    >>> cfg = WorldConfig.from_config({"dt": 0.002, "safety": {"saturation_ms": 10.0}})
    >>> cfg.dt, cfg.safety
    (0.002, {'saturation_ms': 10.0, 'stop_time': 0.05})
    """

    gui: bool = False
    realtime: bool = False            # GUI: sleep so that the simulation runs in real time
    dt: float = 1e-3
    board: dict = field(default_factory=lambda: dict(centre=[0.5, 0.0, 0.15], size=[0.6, 0.4],
                                                     margin=0.02, touch_tolerance=1e-3))
    # model_every / model_tolerance: M and J evaluated every this many steps, or earlier
    # once a joint has moved this far (rad) (p2a.sim.physics.panda.Panda)
    robot: dict = field(default_factory=lambda: dict(pen_offset=0.16, joint_noise=1e-4, seed=0,
                                                     model_every=50, model_tolerance=0.002))
    controller: dict = field(default_factory=lambda: {k: list(v) if isinstance(v, tuple) else v
                                                      for k, v in GAINS.items()})
    compliant: dict = field(default_factory=lambda: dict(
        K=[0.0, 0.0, 1500.0, 40.0, 40.0, 40.0], D=[25.0, 25.0, 80.0, 2.0, 2.0, 2.0]))
    ink_spacing: float = 2e-4
    threads: int | None = 1           # torch intra-op threads (tiny tensors: 1 is fastest)
    settle: float = 0.3               # s of holding after placing the robot / after a path
    travel: dict = field(default_factory=lambda: dict(lift=0.02, speed=0.08))
    # torque saturation for longer than saturation_ms stops the arm (joint-space braking with
    # time constant stop_time, gravity compensated), as libfranka's reflexes do
    safety: dict = field(default_factory=lambda: dict(saturation_ms=20.0, stop_time=0.05))
    # reachability of a path: IK residual tolerance (m), joint-limit margin (rad), how
    # densely the path is checked (m of path between checked points), the smallest singular
    # value of the pen-tip Jacobian accepted (>= 0.116 everywhere on the default board)
    reach: dict = field(default_factory=lambda: dict(tolerance=1e-3, joint_margin=0.02,
                                                     spacing=0.004, min_singular=0.06))

    @classmethod
    def from_config(cls, cfg) -> WorldConfig:
        cfg = dict(cfg or {})
        known = set(cls.__dataclass_fields__)
        unknown = sorted(set(cfg) - known)
        if unknown:
            raise ValueError(f"unknown sim settings {unknown}")
        base = cls()
        for k, v in cfg.items():
            if isinstance(getattr(base, k), dict):
                v = {**getattr(base, k), **dict(v)}
            setattr(base, k, v)
        return base
