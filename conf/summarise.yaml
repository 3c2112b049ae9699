# python -m experiments.summarise inputs=[multirun/benchmark/<date>]
# Merges every cases.csv / classification.csv / gallery.json found under the inputs (files or
# folders, searched recursively) and writes the merged CSVs, summary.md, results.json and the
# figures into this run's dir.
inputs: ???             # list of folders or files
title: LASA benchmark (cross-demo protocol)
require_complete: true   # fail (after writing the merge) when a job's or shard's results are missing
readme_snippet: true    # also write readme_snippet.md: the tables + the commands that made them

hydra:
  run:
    dir: outputs/summarise/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
