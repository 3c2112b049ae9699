# movement_primitives' ProMP over the renditions (mapped into rendition 0's frame, arc-length
# phase), conditioned on the prompt; with one demonstration (the single-demo benchmark) its
# covariance is the isotropic prior alone; the conditioned mean runs to phase 1. Settings:
# p2a.predictors.promp.ProMPPeer. See p2a/bench/peers.py.
_target_: p2a.bench.method.Method
_recursive_: false
name: promp
label: ProMP
model:
  _target_: p2a.predictors.promp.ProMPPeer
