# The main job: a simulated Panda takes over a skill from a prompt.
#   python -m experiments.takeover                      # passive: teleoperation lost, treble clef
#   python -m experiments.takeover scenario=active      # drag and release, alpha / s library
#   python -m experiments.takeover sim.gui=true         # watch it in the PyBullet window
#   python -m experiments.takeover video=true           # also write takeover.gif
defaults:
  - sim: panda
  - scenario: passive
  - _self_

model: default               # GeoGP preset name or field dict (p2a.GeoGP.from_config)
video: false                 # GIF of the arm from TinyRenderer camera images
video_every: 0.1             # s between frames
video_size: [320, 240]
video_file: takeover.gif
picture: takeover.png

hydra:
  run:
    dir: outputs/takeover/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/takeover/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
