# Align the best-matching demo prefix to the prompt (2-D Umeyama similarity) and replay the
# rest of the demo through it: the strongest simple peer. Its model node is the schema
# replay_model (experiments.ReplayModel): GeoGP's default tempo prior and coarse pass.
defaults:
  - /replay_model@model
  - _self_
_target_: p2a.bench.method.Method
_recursive_: false
name: procrustes_replay
label: ProcrustesReplay
