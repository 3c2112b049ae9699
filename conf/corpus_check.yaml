# python -m experiments.corpus_check [corpus=planar|space|compound] [half=dev|test] [rate=2] [model.preset=paper]
# Every setting and its default: experiments.corpus_check.CorpusCheckApp (the schema below).
defaults:
  - corpus_check_schema
  - _self_

hydra:
  run:
    dir: outputs/corpus_check/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
