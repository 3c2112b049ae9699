# Drawings of several strokes (p2a.bench.strokes): exact copies, other drawers, recognition.
#   python -m experiments.strokes                  # the test half (Early_Aramaic, Sanskrit)
#   python -m experiments.strokes half=dev         # the dev half (Greek, Japanese_(katakana), Latin)
#   python -m experiments.strokes sections=[exact] limit=5 drawers=[2,5,8]
# Every setting and its default: experiments.strokes.StrokesApp (the schema below).
defaults:
  - strokes_schema
  - _self_

hydra:
  help:
    app_name: strokes
    header: |
      python -m experiments.strokes (p2a-strokes): Omniglot drawings of several strokes; exact
      copies cut at a lift, other drawers' drawings against replay, recognition against $P.
  run:
    dir: outputs/strokes/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/strokes/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
