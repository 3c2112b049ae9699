# GeoGP exactly as the paper's §IV-A: w = 10, ξ features (3w inputs), ARD RBF with
# ℓ = 1, σf² = 1, σn² = 0.01 fixed, start heading + checkpoint scale alignment.
# The paper's stopping rule (E_sigma, E_d) ends the rollout.
# Deliberately ignores the kernel / alignment groups: this row is the paper, not a tuning.
_target_: p2a.bench.method.Method
_recursive_: false
name: geogp_paper
label: GeoGP (paper)
classify: true          # also run the skill-library study with these settings
model:
  _target_: p2a.GeoGP
  preset: paper
