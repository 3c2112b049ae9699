# python -m experiments.benchmark                      # GeoGP default on all 30 shapes
# python -m experiments.benchmark -m model=geogp_paper,geogp,cartesian_gp,procrustes_replay,dmp
# python -m experiments.summarise inputs=[multirun/benchmark/<date>]
# Quick look:  benchmark.shapes=[Angle,Line] benchmark.max_cases=20
# 3-D:         data.surface=mixed (LASA drawn onto curved surfaces; random SO(3) rotations)
# Every setting and its default: experiments.benchmark.BenchmarkApp (the schema below).
defaults:
  - benchmark_schema
  - model: geogp
  - kernel: null        # conf/kernel/*: overrides GeoGP default's GP settings when chosen
  - alignment: null     # conf/alignment/*: overrides GeoGP default's alignment when chosen
  - override hydra/launcher: local   # joblib, 2 processes; hydra/launcher=slurm on SLURM
  - _self_

hydra:
  help:
    app_name: benchmark
    header: |
      python -m experiments.benchmark (p2a-benchmark): LASA's other demonstrations of each shape,
      moved and cut part-way, completed by a model (model=geogp, procrustes_replay, dmp, ...);
      shape error, stop, tube coverage and recognition per case, into the run directory.
      Summarise a sweep with python -m experiments.summarise; docs/benchmark.md has the results.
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
