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
