# Active takeover (paper §IV-C): the operator drags the compliant arm along the start of a
# skill and lets go; the skill is classified from the library and completed.
# Defaults and allowed values: p2a.sim.takeover.settings.ActiveScenario (also the schema below); this
# file mirrors the defaults (tests/test_config_sources.py); every value is checked at start.
defaults:
  - active_schema
  - _self_
name: active
library:                     # skill name -> where its demonstration's centroid sits (u, v)
  alpha: [-0.2, 0.02]
  s: [-0.06, 0.0]
skill: s                     # the skill the operator starts
draw_demo: false
intended: {scale: 1.2, angle_deg: -15.0, at: [0.15, 0.0]}
release_fraction: 0.45       # the hand lets go after this fraction of the drawing time
hand: {stiffness: 400.0, damping: 20.0, max_force: 20.0, speed: 1.0}
release: {hold_force: 1.0, release_force: 0.3, dwell: 0.03}   # N, N, s (estimated external force)
release_timeout: 1.0         # give up (hold) if no release is detected this long after it
keep_drawing:                # released before the library committed: the arm says "keep drawing",
  retries: 0                 # stays compliant, and the operator takes the pen again (at most this often)
  extra_fraction: 0.1        # ... after regrab_delay s, for this much more of the skill
  regrab_delay: 0.5
sample_dt: 0.05
gate:                        # the tube gates the robot (p2a.sim.takeover.gate); skill size = demo bbox diagonal x found scale
  level: 0.95                # the calibrated tube used
  slow_fraction: 0.15        # slow down where its half-width exceeds this fraction of the skill's size ...
  max_fraction: 0.3          # ... down to min_speed at this fraction, and hold where it exceeds it
  min_speed: 0.3
blend_samples: 10
head_samples: 16             # the arm starts once this many predicted samples are planned and checked;
                             # the rest is planned while it draws them (0: wait for the whole plan)
hold_time: 1.0
ramp: 0.3
truncate: null
infeasible: prefix           # a continuation the arm cannot execute: prefix (then hold) | refuse
checkpoint: null             # load the SkillLibrary from this file instead of fitting it
