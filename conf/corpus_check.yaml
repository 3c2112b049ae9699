# python -m experiments.corpus_check [half=dev|test] [model.preset=paper]
model:
  _target_: p2a.GeoGP        # GeoGP(): the project's best settings
half: null                   # dev | test | null (both)
fractions: [0.3, 0.5, 0.7]
seed: 0
hydra:
  run:
    dir: outputs/corpus_check/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
