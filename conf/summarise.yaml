# python -m experiments.summarise inputs=[multirun/benchmark/<date>]
# Merges every cases.csv / classification.csv / gallery.json found under the inputs (files or
# folders, searched recursively) and writes the merged CSVs, summary.md, results.json and the
# figures into this run's dir.
# Every setting and its default: experiments.summarise.SummariseApp (the schema below).
defaults:
  - summarise_schema
  - _self_

hydra:
  run:
    dir: outputs/summarise/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
