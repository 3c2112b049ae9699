# movement_primitives' ProMP over the renditions (mapped into rendition 0's frame, arc-length
# phase), conditioned on the prompt; with one demonstration (the single-demo benchmark) its
# covariance is the isotropic prior alone. See p2a/bench/peers.py.
_target_: p2a.bench.method.Method
_recursive_: false
name: promp
label: ProMP
horizon: model          # the conditioned mean runs to phase 1
model:
  _target_: p2a.predictors.promp.ProMPPeer
  n_weights_per_dim: 25
  prior_std: 0.05       # x rendition 0's extent: the isotropic weight prior
  obs_std: 0.005        # x rendition 0's extent: the prompt's conditioning noise
