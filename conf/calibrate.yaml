# Tube calibration (p2a.uncertainty): fit on the LASA dev half, report the test half once.
#   python -m experiments.calibrate                         # all four methods, writes run dir
#   python -m experiments.calibrate write_bundled=true docs=true   # refresh p2a/_calibration + docs/
# Sharded (e.g. on SLURM, docs/cluster.md), then merged: the same files, bit for bit:
#   python -m experiments.calibrate -m hydra/launcher=slurm shard.count=4 shard.index=0,1,2,3
#   python -m experiments.calibrate merge=[multirun/calibrate/<date>]
defaults:
  - override hydra/launcher: local   # joblib, 2 processes; hydra/launcher=slurm on SLURM
  - _self_

methods:                     # calibration name -> how the benchmark builds and calls the model
  default:  {model: {_target_: p2a.GeoGP}, horizon: model, repeat: true}   # also default_repeat
  paper:    {model: {_target_: p2a.GeoGP, preset: paper}, horizon: model}
  cartesian_gp: {model: {_target_: p2a.CartesianGP}, horizon: demo}
  procrustes_replay: {model: {_target_: p2a.ProcrustesReplay, pace_range: 1.5, pace_weight: 0.3, tempo_range: 4.0, tempo_factor: 2.0, coarse_points: 32}, horizon: model}
only: null                   # a list of method names to run (null: all)
calibrate:                   # the dev half: what the calibration is fitted on
  fractions: [0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6]
  jitter: [0.0, 0.0005]
repeats:                     # <name>_repeat: each demo moved as its own prompt (p2a.bench.repeats)
  fractions: [0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6]
  jitter_steps: [0.0, 0.1, 0.25]   # i.i.d. noise, × the demo's mean sample spacing
  warps: [0.0, 0.005, 0.01, 0.02]   # smooth displacement along the curve, largest offset × bbox diagonal
  skip_kinds: [long]         # the corpus's 1000-sample demos: slow, and no different here
evaluate:                    # the test half, the issue's protocol
  fractions: [0.3, 0.5]
  jitter: [0.0005]
  levels: [0.5, 0.8, 0.95]
seed: 0
shard:                       # count > 1: complete one shard's cases (round robin over the sorted
  index: 0                   # shapes) and save them as records.npz + shard.json; no fit
  count: 1
merge: null                  # folders holding shards (searched recursively): fit from their records
write_bundled: false         # also write p2a/_calibration/<name>.json (the shipped calibrations)
docs: false                  # also write docs/uncertainty_*.png
hydra:
  run:
    dir: outputs/calibrate/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/calibrate/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}_shard${shard.index}
  job:
    chdir: false
  callbacks:            # a job that raised ends FAILED in SLURM (p2a.bench.sweeps)
    slurm_job_status:
      _target_: p2a.bench.sweeps.SlurmJobStatus
