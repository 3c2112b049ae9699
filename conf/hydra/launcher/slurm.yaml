# SLURM cluster launcher (Hydra's submitit plugin): each multirun job becomes one SLURM job.
#   pip install hydra-submitit-launcher
#   python -m experiments.benchmark -m hydra/launcher=slurm \
#       model=geogp_paper,geogp,cartesian_gp,procrustes_replay,dmp \
#       benchmark.shard.count=4 benchmark.shard.index=0,1,2,3 \
#       hydra.launcher.partition=<your partition>
#   python -m experiments.summarise inputs=[multirun/benchmark/<date>]
# Every other submitit_slurm field can be set the same way (hydra.launcher.<field>=...).
defaults:
  - submitit_slurm

timeout_min: 60
cpus_per_task: 2
tasks_per_node: 1
mem_gb: 8
nodes: 1
partition: null
array_parallelism: 64
setup:
  - export OMP_NUM_THREADS=1
