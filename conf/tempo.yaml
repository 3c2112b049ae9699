# Prompts drawn at another pace (p2a.bench.tempo): the other demonstrations of LASA's shapes, moved, redrawn
# `rate` times as fast at the same sampling rate, 0.5 mm jitter, cut at `fraction`.
#   python -m experiments.tempo              # the test half
#   python -m experiments.tempo half=dev
# Every setting and its default: experiments.tempo.TempoApp (the schema below).
defaults:
  - tempo_schema
  - _self_

hydra:
  run:
    dir: outputs/tempo/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
