# The default multirun launcher: Hydra's joblib plugin, jobs as local processes.
# 2 jobs side by side (each job limits itself to `threads` torch/BLAS threads).
#   python -m experiments.benchmark -m model=geogp,cartesian_gp hydra.launcher.n_jobs=4
defaults:
  - joblib

n_jobs: 2
