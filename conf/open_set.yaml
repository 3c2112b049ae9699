# Open-set recognition (p2a.skills.open_set): fit the rule on the LASA dev half, report the test half.
#   python -m experiments.open_set                       # fit + report, writes the run dir
#   python -m experiments.open_set write_bundled=true    # also refresh p2a/_open_set/default.json
# Per half, the single-shape sets alternate between "known" (their reference demo, demo 0, is
# a skill of the library) and "absent"; the prompts are every other person's demo of every
# set of the half, moved by a random similarity and cut at each fraction of its arc length.
fractions: [0.2, 0.3, 0.5, 0.7, 0.9]
jitter: [0.0005]
edges: [0.0, 0.25, 0.4, 0.55, 0.7, 0.85, 1.0]   # bands of the best skill's matched fraction
quantile: 0.02               # share of the dev half's absent prompts let through per band
model: {preset: default}     # the skills' GeoGP settings
seed: 0
write_bundled: false
docs: false                  # also write docs/classification_reliability.png (a checkout only)
hydra:
  run:
    dir: outputs/open_set/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
