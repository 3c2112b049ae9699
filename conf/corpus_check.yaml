# python -m experiments.corpus_check [corpus=planar|space|compound] [half=dev|test] [rate=2] [model.preset=paper]
model:
  _target_: p2a.GeoGP        # GeoGP(): the project's best settings
corpus: planar               # planar (p2a.datasets.corpus) | space (p2a.datasets.space_corpus, 3-D) | compound (p2a.datasets.compound_corpus)
half: null                   # dev | test | null (both)
fractions: [0.3, 0.5, 0.7]
rate: 1.0                    # prompt and truth redrawn this many times as fast (p2a.bench.tempo)
seed: 0
hydra:
  run:
    dir: outputs/corpus_check/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
