# Passive takeover (paper §IV-B): teleoperation is lost part-way, GeoGP completes the skill.
name: passive
demo: treble_clef            # bundled demo, p2a.data.load_demo
demo_at: [-0.13, 0.0]        # where the demonstration's centroid sits on the board (u, v)
draw_demo: true              # the robot draws the demonstration first
intended:                    # the moved / rotated / scaled shape the operator draws
  scale: 0.8
  angle_deg: 25.0
  at: [0.13, 0.0]
operator: {gain: 10.0, feedback: 2.0, speed: 1.0}   # gamma, visual feedback (1/s), pace
channel: {latency: 0.05, jitter: 0.01, loss: 0.05, seed: 0}
cut_fraction: 0.4            # the link is cut after this fraction of the drawing time
watchdog_timeout: 0.2        # s of silence before the link is declared lost
command_ttl: 0.1             # a received velocity command is used for at most this long (s)
sample_dt: 0.05              # 20 Hz: commands, measured prompt, prediction
max_std: null                # hold where the per-step posterior std exceeds this (null: GeoGP's delta_sigma)
blend_samples: 10            # samples over which the held pose blends into the prediction
hold_time: 1.0               # s to hold when there is nothing to execute
ramp: 0.3                    # s to start from / come to rest
truncate: null               # execute at most this many predicted samples (tests)
