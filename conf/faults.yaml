# The fault matrix: seeded takeover runs under faults, each must end in a true outcome.
#   python -m experiments.faults                 # the matrix (full takeover runs, a few minutes)
#   python -m experiments.faults quick=true      # short shapes, a subset (the test)
#   python -m experiments.faults mode=link       # watchdog false alarms, channel only (no physics)
# Writes faults.csv / faults.md (or link.csv / link.md) into the run dir and prints the table.
defaults:
  - _self_

mode: matrix                 # matrix | link
quick: false
model:                       # GeoGP preset name or field dict (p2a.GeoGP.from_config)
  preset: default
  calibration: default_repeat   # the operator repeats the demonstrated skill: the tube
                                # calibrated on repeats (experiments.calibrate), not strangers
goals: {}                    # overrides of the takeover goals (p2a.sim.takeover.outcome.Goals)
sim: {}                      # world overrides for every case
seed: 0                      # channel and joint-noise seed of every case

# A case: scenario (passive | active), set (scenario overrides), sim (world overrides),
# fault (corrupt_checkpoint: the skill is loaded from a checkpoint cut mid-write),
# expect (the outcomes that are true for it), stop (the stop reasons that are, if given),
# quick (what replaces `set` with quick=true, where the short shape needs other numbers).
cases:
  nominal: {scenario: passive, expect: [completed]}
  nominal_active: {scenario: active, expect: [completed]}
  # 20 % loss: the pen lags the lost commands, bending the prompt by up to 0.7 mm at the cut,
  # and the continuation drifts from it (docs/faults.md): completing is not guaranteed
  loss_20: {scenario: passive, set: {channel: {loss: 0.2, latency: 0.1, jitter: 0.05}},
            expect: [completed, held]}
  loss_40_latency_300ms: {scenario: passive, set: {channel: {loss: 0.4, latency: 0.3, jitter: 0.1}},
                          expect: [completed, held]}
  early_cut: {scenario: passive, set: {cut_fraction: 0.15}, expect: [completed, held]}
  late_cut: {scenario: passive, set: {cut_fraction: 0.8}, expect: [completed, held]}
  no_cut: {scenario: passive, set: {cut_fraction: null}, expect: [completed],
           stop: ["operator finished"]}
  dead_link: {scenario: passive, set: {cut_fraction: 0.0}, expect: [held], stop: ["hold: link dead"]}
  off_board: {scenario: passive, set: {intended: {scale: 2.0, at: [0.2, 0.08]}}, expect: [held],
              stop: [off_board, refused],
              quick: {intended: {scale: 1.5, angle_deg: 90.0, at: [0.25, 0.0]}}}
  unreachable: {scenario: passive, sim: {board: {size: [0.8, 1.0]}},
                set: {intended: {scale: 2.2, angle_deg: 180.0, at: [0.0, -0.2]}},
                expect: [held], stop: [unreachable, singular, joint_limit, refused],
                quick: {intended: {scale: 2.2, angle_deg: 0.0, at: [0.2, -0.2]}}}
  joint_noise_3mrad: {scenario: passive, sim: {robot: {joint_noise: 0.003}},
                      expect: [completed, held]}
  short_drag: {scenario: active, set: {release_fraction: 0.1}, expect: [held]}
  corrupt_checkpoint: {scenario: passive, fault: corrupt_checkpoint, expect: [aborted],
                       stop: [aborted]}
  nan_stream: {scenario: passive, set: {channel: {corrupt: 0.1}}, expect: [completed, held],
               quick: {channel: {corrupt: 0.1}, truncate: 10}}

quick_cases: [nominal, dead_link, off_board, corrupt_checkpoint, nan_stream]
quick_set:                   # with quick=true, under every case's settings
  passive: {demo: alpha, draw_demo: false, cut_fraction: 0.6}
  active: {}
quick_sim: {controller: {backend: numpy}}

link:                        # mode=link: the passive link, no physics
  runs: 200
  cut_fraction: 0.4          # of the default passive drawing time
  commit_delay: 0.03         # s from a firing to the takeover's commit (prediction + reach check)
  watchdogs: [adaptive, fixed]   # adaptive: the scenario's watchdog; fixed: its timeout, not learnt
  levels:
    - {loss: 0.0, latency: 0.05, jitter: 0.0}
    - {loss: 0.05, latency: 0.05, jitter: 0.01}
    - {loss: 0.05, latency: 0.05, jitter: 0.1}
    - {loss: 0.2, latency: 0.1, jitter: 0.05}
    - {loss: 0.4, latency: 0.3, jitter: 0.1}

hydra:
  run:
    dir: outputs/faults/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
