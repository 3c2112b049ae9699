# movement_primitives' DMP fitted on the reference demo, restarted at the prompt's last point
# and phase, and GIVEN THE TRUE GOAL of the moved target (an oracle advantage, flagged in the
# tables). See p2a/predictors/dmp.py for phase / velocity handling.
_target_: p2a.bench.method.Method
_recursive_: false
name: dmp
label: DMP
horizon: model          # runs to the end of the demo's execution time
oracle_goal: true
model:
  _target_: p2a.predictors.dmp.DMPPeer
  dt: 0.05
  n_weights_per_dim: 30
  phase: time           # time | arclength
