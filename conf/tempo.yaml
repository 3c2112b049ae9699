# Prompts drawn at another pace (p2a.bench.tempo): other people's LASA demos, moved, redrawn
# `rate` times as fast at the same sampling rate, 0.5 mm jitter, cut at `fraction`.
#   python -m experiments.tempo              # the test half
#   python -m experiments.tempo half=dev
half: test
rates: [0.33, 0.5, 0.67, 1.0, 1.5, 2.0, 3.0]
fraction: 0.5
jitter: 0.0005
seed: 0
max_targets: null           # other people's demos per shape (null: all)
classify: true              # also top-1 of a 26-skill library built with each GeoGP method
failed_above: 0.3           # a prompt whose shape error exceeds this counts as failed
methods:                    # name -> GeoGP settings (p2a.GeoGP.from_config), or a _target_ node
  default: {}               # GeoGP()
  # the default's tempo prior before it admitted other paces
  tempo_1.5: {alignment: {name: procrustes, pace_range: 1.5, pace_weight: 0.3}}
  replay: {_target_: p2a.ProcrustesReplay, pace_range: 1.5, pace_weight: 0.3, tempo_range: 4.0, tempo_factor: 2.0,
           coarse_points: 32}   # the same alignment
hydra:
  run:
    dir: outputs/tempo/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
