# Tube calibration (p2a.uncertainty): fit on the LASA dev half, report the test half once.
#   python -m experiments.calibrate                         # all four methods, writes run dir
#   python -m experiments.calibrate write_bundled=true docs=true   # refresh p2a/_calibration + docs/
# Sharded (e.g. on SLURM, docs/cluster.md), then merged: the same files, bit for bit:
#   python -m experiments.calibrate -m hydra/launcher=slurm shard.count=4 shard.index=0,1,2,3
#   python -m experiments.calibrate merge=[multirun/calibrate/<date>]
# Every setting and its default: experiments.calibrate.CalibrateApp (the schema below).
defaults:
  - calibrate_schema
  - override hydra/launcher: local   # joblib, 2 processes; hydra/launcher=slurm on SLURM
  - _self_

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
