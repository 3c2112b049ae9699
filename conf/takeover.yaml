# The main job: a simulated Panda takes over a skill from a prompt.
#   python -m experiments.takeover                      # passive: teleoperation lost, treble clef
#   python -m experiments.takeover scenario=active      # drag and release, alpha / s library
#   python -m experiments.takeover scenario=spatial     # a 3-D skill in the air above the board
#   python -m experiments.takeover sim.gui=true         # watch it in the PyBullet window
#   python -m experiments.takeover video=true           # also write takeover.gif
#   python -m experiments.takeover learn=true scenario.cut_fraction=null   # learn from the operator
# Every default is written once, in the schemas these lines select: the app's own settings
# (video, picture, learn, the model: p2a.sim.takeover.setup.TAKEOVER_MODEL) in
# experiments.takeover.TakeoverApp, the scenarios' in their modules
# (p2a/sim/scenarios/<name>.py, e.g. PassiveSettings), the world's in
# p2a.sim.physics.world_config.WorldConfig, the goals in p2a.sim.takeover.outcome.Goals. This
# file only selects them and sets what differs; every value is checked before anything is
# simulated.
defaults:
  - takeover_schema          # the app's settings: experiments.takeover.TakeoverApp
  - sim: panda
  - scenario: passive        # a registered scenario (p2a.sim.scenarios): passive | active | spatial
  - goals_schema@goals       # typed goals: p2a.sim.takeover.outcome.Goals
  - override hydra/help: takeover   # --help: the scenarios and the settings (conf/hydra/help)
  - _self_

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
