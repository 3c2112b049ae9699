# python -m experiments.benchmark                      # GeoGP default on all 30 shapes
# python -m experiments.benchmark -m model=geogp_paper,geogp,cartesian_gp,procrustes_replay,dmp
# python -m experiments.summarise inputs=[multirun/benchmark/<date>]
# Quick look:  benchmark.shapes=[Angle,Line] benchmark.max_cases=20
# 3-D:         data.surface=mixed (LASA drawn onto curved surfaces; random SO(3) rotations)
defaults:
  - model: geogp
  - kernel: null        # conf/kernel/*: overrides GeoGP default's GP settings when chosen
  - alignment: null     # conf/alignment/*: overrides GeoGP default's alignment when chosen
  - override hydra/launcher: local   # joblib, 2 processes; hydra/launcher=slurm on SLURM
  - _self_

benchmark:
  shapes: all           # all | dev | test | a shape name | a list of names / halves
  shard:                # round robin over the selected shapes (sorted)
    index: 0
    count: 1
  references: [0]       # which demo of each shape is fitted on (the others are prompts)
  fractions: [0.2, 0.3, 0.5]   # prompt length, as a fraction of the target's arc length
  jitter: [0.0, 0.0005]  # std (m) of noise added to the prompt samples; 0 = clean
  seed: 0
  scale_range: [0.5, 2.0]
  translation_range: 0.2  # metres, each axis
  rotate: true
  min_prompt: 12        # fewest prompt samples (models need at least their window)
  max_targets: null     # target demos per (shape, reference); null = all
  max_cases: null       # evenly spaced subset of the generated cases; null = all

data:                   # LASA preparation (p2a.datasets.lasa.prepare)
  n_samples: 200        # resampled uniformly in time
  unit_scale: 0.004     # metres per LASA unit: the largest shape spans ~20 cm
  resample: time        # time | arclength
  surface: null         # null: planar LASA; 3-D: every person's demo of a shape drawn onto one
                        # surface — cylinder | sphere | saddle | bent_board | mixed (in turn)

classify:
  enabled: true         # runs for methods with classify: true (the GeoGP rows)
  fractions: [0.2, 0.3, 0.5]
  jitter: [0.0, 0.0005]

gallery:
  cases: 8              # example completions kept for the gallery figure
  fraction: 0.3
  jitter: 0.0

progress: true          # tqdm bar over cases
threads: 1              # torch / BLAS threads per job (jobs run side by side)

hydra:
  run:
    dir: outputs/benchmark/${now:%Y-%m-%d_%H-%M-%S}_${hydra:runtime.choices.model}
  sweep:
    dir: multirun/benchmark/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}_${hydra:runtime.choices.model}_shard${benchmark.shard.index}
  job:
    chdir: false
  callbacks:            # a job that raised ends FAILED in SLURM (p2a.bench.sweeps)
    slurm_job_status:
      _target_: p2a.bench.sweeps.SlurmJobStatus
