# SLURM cluster launcher (Hydra's submitit plugin): each multirun job becomes one SLURM job.
#   pip install -e ".[slurm]"        # hydra-submitit-launcher
#   python -m experiments.benchmark -m hydra/launcher=slurm \
#       model=geogp_paper,geogp,cartesian_gp,procrustes_replay,dmp \
#       benchmark.shard.count=4 benchmark.shard.index=0,1,2,3 \
#       hydra.launcher.partition=<your partition>
#   python -m experiments.summarise inputs=[multirun/benchmark/<date>]
# submitit_slurm's defaults hold for the rest (timeout_min 60, one task on one node, no
# partition: the cluster's default); every field can be set the same way
# (hydra.launcher.<field>=...).
# On a real cluster, usually: partition, account (and qos), timeout_min (under the
# partition's MaxTime), and setup lines that load the job's environment, e.g.
#   setup: [module load python/3.11, source /shared/p2a/.venv/bin/activate, export OMP_NUM_THREADS=1]
# A file of your own beside this one (defaults: [slurm], then those fields) keeps them.
# To try it here: scripts/local-slurm start (a one-node cluster). See docs/cluster.md.
defaults:
  - submitit_slurm

cpus_per_task: 2
mem_gb: 8
array_parallelism: 64
setup:
  - export OMP_NUM_THREADS=1
