# Mid-skill prompts (p2a.bench.mid_skill): other people's LASA demos, moved, 35 % prompts that
# start part-way through the skill, prefix-only vs segment alignment.
#   python -m experiments.mid_skill              # the test half
#   python -m experiments.mid_skill half=dev
half: test
starts: [0.0, 0.1, 0.25, 0.4]
length: 0.35
seed: 0
max_targets: null           # other people's demos per shape (null: all)
classify: true              # also top-1 of a 26-skill library built with each method's settings
methods:                     # name -> GeoGP settings (p2a.GeoGP.from_config)
  prefix_only: {}                  # GeoGP(): prefixes only
  segments: {preset: segments}     # GeoGP("segments"): coarse to fine, the 2 best skills refined
  # the same, with a start prior for ranking skills (p2a.alignment.procrustes.ProcrustesAlignment start_factor)
  segments_start_prior: {preset: segments, alignment: {name: procrustes, pace_range: 1.5, pace_weight: 3.0, segments: true, coarse_points: 16, start_stride: 8, refine_top: 2, start_factor: 2.0}}
  segments_exhaustive: {alignment: {name: procrustes, pace_range: 1.5, pace_weight: 3.0, segments: true}}
hydra:
  run:
    dir: outputs/mid_skill/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
