# movement_primitives' DMP fitted on the reference demo, restarted at the prompt's last point
# and phase, and GIVEN THE TRUE GOAL of the moved target (an oracle advantage, flagged in the
# tables); it runs to the end of the demo's execution time. Settings: p2a.predictors.dmp.DMPPeer
# (phase / velocity handling there).
_target_: p2a.bench.method.Method
_recursive_: false
name: dmp
label: DMP
oracle_goal: true
model:
  _target_: p2a.predictors.dmp.DMPPeer
