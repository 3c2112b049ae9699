# Passive takeover (paper §IV-B): teleoperation is lost part-way, GeoGP completes the skill.
# Defaults and allowed values: p2a.sim.takeover.settings.PassiveScenario (also the schema below); this
# file mirrors the defaults (tests/test_config_sources.py); every value is checked at start.
defaults:
  - passive_schema
  - _self_
name: passive
demo: treble_clef            # bundled demo, p2a.datasets.demos.load_demo
demo_at: [-0.13, 0.0]        # where the demonstration's centroid sits on the board (u, v)
draw_demo: true              # the robot draws the demonstration first
intended:                    # the moved / rotated / scaled shape the operator draws
  scale: 0.8
  angle_deg: 25.0
  at: [0.13, 0.0]
operator: {gain: 10.0, feedback: 2.0, speed: 1.0}   # gamma, visual feedback (1/s), pace
channel:                     # s, s, probability, seed, probability of a NaN payload
  {latency: 0.05, jitter: 0.01, loss: 0.05, seed: 0, corrupt: 0.0}
cut_fraction: 0.4            # the link is cut after this fraction of the drawing time (null: never)
watchdog:                    # p2a.sim.network.link.Watchdog, armed from the start
  timeout: 0.2               # s of silence: the floor of the learnt timeout
  connect_timeout: 1.0       # s to wait for the first packets
  adaptive: true             # learn the timeout from loss rate, send period and delay spread
  false_alarm: 1.0e-5        # allowed probability, per packet, of a silence that long on a live link
  max_timeout: 1.0           # s, the learnt timeout's ceiling
  window: 200                # packets the statistics look back on
  min_packets: 3             # packets seen before the timeout is learnt
command_ttl: 0.1             # a received velocity command is used for at most this long (s)
done_time: 0.25              # s the operator sends "finished" messages after the last command
sample_dt: 0.05              # 20 Hz: commands, measured prompt, prediction
gate:                        # the tube gates the robot (p2a.sim.takeover.gate); skill size = demo bbox diagonal x found scale
  level: 0.95                # the calibrated tube used
  slow_fraction: 0.15        # slow down where its half-width exceeds this fraction of the skill's size ...
  max_fraction: 0.3          # ... down to min_speed at this fraction, and hold where it exceeds it
  min_speed: 0.3
blend_samples: 10            # samples over which the held pose blends into the prediction
head_samples: 16             # the arm starts once this many predicted samples are planned and checked;
                             # the rest is planned while it draws them (0: wait for the whole plan)
hold_time: 1.0               # s to hold (and listen for the operator) when there is nothing to execute
ramp: 0.3                    # s to start from / come to rest
truncate: null               # execute at most this many predicted samples (tests)
infeasible: prefix           # a continuation the arm cannot execute: prefix (then hold) | refuse
checkpoint: null             # load the fitted GeoGP from this file instead of fitting it on the demo
