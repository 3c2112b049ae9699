# python -m experiments.core_checks — the core library's headline numbers.
# Every setting and its default: experiments.core_checks.CoreChecksApp (the schema below).
defaults:
  - core_checks_schema
  - _self_

hydra:
  run:
    dir: outputs/core_checks/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
