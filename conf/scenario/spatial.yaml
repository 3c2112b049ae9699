# Spatial takeover (3-D): the arm is guided along a space curve above the board and learns it;
# teleoperation of a moved / turned / tilted / scaled copy is lost part-way and GeoGP completes
# it in 3-D; the pen's path in the air is recorded as a trace (p2a/sim/scenarios/spatial.py).
# Defaults and allowed values: p2a.sim.takeover.settings.SpatialScenario (also the schema below); this
# file mirrors the defaults (tests/test_config_sources.py); every value is checked at start.
defaults:
  - spatial_schema
  - _self_
name: spatial
shape: viviani               # a space curve of p2a.datasets.space_corpus (kind space_curve)
size: 0.12                   # m, longest side of its bounding box
demo_at: [-0.12, 0.0, 0.1]   # board frame (u, v, h) of the demonstration's box centre
intended:                    # the copy the operator draws: scaled, turned about the board normal,
  scale: 0.8                 # tilted about the board's u axis, its centre moved to `at`
  angle_deg: 30.0
  tilt_deg: 20.0
  at: [0.12, 0.0, 0.1]
operator: {gain: 10.0, feedback: 2.0, speed: 1.0}   # gamma, visual feedback (1/s), pace
channel:                     # s, s, probability, seed, probability of a NaN payload
  {latency: 0.05, jitter: 0.01, loss: 0.05, seed: 0, corrupt: 0.0}
cut_fraction: 0.4            # the link is cut after this fraction of the drawing time (null: never)
watchdog:                    # p2a.sim.network.link.Watchdog, armed from the start
  timeout: 0.2
  connect_timeout: 1.0
  adaptive: true
  false_alarm: 1.0e-5
  max_timeout: 1.0
  window: 200
  min_packets: 3
command_ttl: 0.1             # a received velocity command is used for at most this long (s)
sample_dt: 0.05              # 20 Hz: commands, measured prompt and demonstration, prediction
gate:                        # the tube gates the robot (p2a.sim.takeover.gate)
  level: 0.95
  slow_fraction: 0.15
  max_fraction: 0.3
  min_speed: 0.3
blend_samples: 10            # samples over which the held pose blends into the prediction
head_samples: 16             # the arm starts once this many predicted samples are planned and checked;
                             # the rest is planned while it draws them (0: wait for the whole plan)
hold_time: 1.0               # s to hold when there is nothing to execute
ramp: 0.3                    # s to start from / come to rest
truncate: null               # execute at most this many predicted samples (tests)
infeasible: prefix           # a continuation the arm cannot execute: prefix (then hold) | refuse
