# The simulated world (p2a.sim.physics.world.WorldConfig). Gains measured on this Panda model
# (docs: DESIGN.md §4): rotational damping much above ~2 N·m·s/rad is unstable at 1 kHz.
defaults:
  - panda_schema   # the typed schema and every default: p2a.sim.physics.world.WorldConfig
  - _self_
gui: false              # true: open the PyBullet window and draw the ink live
realtime: false         # with gui: sleep so that the simulation runs in real time
dt: 0.001               # 1 kHz torque control
threads: 1              # torch intra-op threads (tiny tensors: 1 is fastest)
board:
  centre: [0.5, 0.0, 0.15]   # world position of the writing surface's centre (m)
  size: [0.6, 0.4]           # along u (world y), along v (world -x)
  margin: 0.02               # targets are clipped this far inside the edges
  touch_tolerance: 0.001     # the pen inks while |height| <= this (geometric contact)
robot:
  pen_offset: 0.16           # hand frame -> pen tip along the hand z axis (m)
  joint_noise: 1.0e-4        # bound of the joint-measurement noise (rad)
  seed: 0
  model_every: 50            # evaluate M and J at least every 50 steps (20 Hz), reuse them between,
  model_tolerance: 0.002     # ... and as soon as a joint has moved this far (rad) since the last
controller:
  K: [1500.0, 1500.0, 1500.0, 40.0, 40.0, 40.0]   # N/m x3, N·m/rad x3
  D: [80.0, 80.0, 80.0, 2.0, 2.0, 2.0]            # N·s/m x3, N·m·s/rad x3
  K_null: 10.0
  D_null: 1.0
  backend: torch             # torch (the law as specified) | numpy (same law, for speed comparison)
compliant:                   # hand guiding: no stiffness along the board, pen held on it
  K: [0.0, 0.0, 1500.0, 40.0, 40.0, 40.0]
  D: [25.0, 25.0, 80.0, 2.0, 2.0, 2.0]
ink_spacing: 0.0002          # ink points closer than this are merged (m)
settle: 0.3                  # hold after placing the arm / after each path (s)
travel: {lift: 0.02, speed: 0.08}
safety:                      # like libfranka's reflexes: sustained saturation stops the arm
  saturation_ms: 20.0        # torque saturated this long -> brake (gravity compensated) and abort
  stop_time: 0.05            # s, time constant of the joint-space braking
reach:                       # checked before the arm draws a path (p2a.sim.takeover.reach)
  tolerance: 0.001           # m, largest IK residual accepted
  joint_margin: 0.02         # rad kept from every joint limit
  spacing: 0.004             # m of path between points put through IK
  min_singular: 0.06         # smallest singular value of the pen-tip Jacobian (stretched arm: ~0)
