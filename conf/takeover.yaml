# The main job: a simulated Panda takes over a skill from a prompt.
#   python -m experiments.takeover                      # passive: teleoperation lost, treble clef
#   python -m experiments.takeover scenario=active      # drag and release, alpha / s library
#   python -m experiments.takeover scenario=spatial     # a 3-D skill in the air above the board
#   python -m experiments.takeover sim.gui=true         # watch it in the PyBullet window
#   python -m experiments.takeover video=true           # also write takeover.gif
#   python -m experiments.takeover learn=true scenario.cut_fraction=null   # learn from the operator
# Every value is checked before anything is simulated (p2a.sim.takeover.settings).
defaults:
  - sim: panda
  - scenario: passive
  - goals_schema@goals   # typed goals: p2a.sim.takeover.outcome.Goals
  - override hydra/help: takeover   # --help: the scenarios and the settings (conf/hydra/help)
  - _self_

model:                       # GeoGP preset name or field dict (p2a.GeoGP.from_config)
  preset: default
  calibration: default_repeat   # the operator repeats the demonstrated skill: the tube
                                # calibrated on repeats (experiments.calibrate), not strangers
goals:                       # a run that misses one is never "completed" (null: not judged)
  ink_error_mm: 5.0          # mean distance of the ink to the intended shape
  path_error_mm: 5.0         # spatial: mean distance of the pen's trace to the intended path
  tracking_rms_mm: 2.0       # pen tip vs the commanded path, autonomous part
  takeover_latency_ms: 50.0  # watchdog firing / release -> first autonomous motion
  ink_coverage: 0.95         # share of the intended continuation inked ...
  coverage_tolerance_mm: 2.0 # ... within this distance
video: false                 # GIF of the arm from TinyRenderer camera images
video_every: 0.1             # s between frames
video_size: [320, 240]
video_file: takeover.gif
picture: takeover.png
learn: false                 # a run the operator finished themselves adds their trace as a rendition
learn_checkpoint: learned.pt # ... and the model with it is saved here (relative to the run dir)

hydra:
  run:
    dir: outputs/takeover/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/takeover/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
  job_logging:               # takeover.log in the run dir: scenario, phases, outcome, outputs;
    root:                    # the console keeps its one outcome line (and outputs:)
      handlers: [file]
