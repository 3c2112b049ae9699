# Align the best-matching demo prefix to the prompt (2-D Umeyama similarity) and replay the
# rest of the demo through it: the strongest simple peer.
_target_: p2a.bench.method.Method
_recursive_: false
name: procrustes_replay
label: ProcrustesReplay
horizon: model          # a replay ends where the demo ends
model:
  _target_: p2a.ProcrustesReplay
  points: 64
  pace_range: 1.5     # the same tempo prior and coarse pass as GeoGP's default preset, so
  pace_weight: 0.3    # the two share their alignment and differ only in what follows it
  tempo_range: 4.0
  tempo_factor: 2.0
  coarse_points: 32
