# python -m experiments.perf — speed and memory of the prediction path.
# Every setting and its default: experiments.perf.PerfApp (the schema below).
defaults:
  - perf_schema
  - _self_

hydra:
  job:
    chdir: false
