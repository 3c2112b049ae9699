# Open-set recognition (p2a.skills.open_set): fit the rule on the LASA dev half, report the test half.
#   python -m experiments.open_set                       # fit + report, writes the run dir
#   python -m experiments.open_set write_bundled=true    # also refresh p2a/_open_set/default.json
# Per half, the single-shape sets alternate between "known" (their reference demo, demo 0, is
# a skill of the library) and "absent"; the prompts are every other demonstration of every
# set of the half, moved by a random similarity and cut at each fraction of its arc length.
# Every setting and its default: experiments.open_set.OpenSetApp (the schema below).
defaults:
  - open_set_schema
  - _self_

hydra:
  run:
    dir: outputs/open_set/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
