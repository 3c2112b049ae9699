# ProcrustesReplay over each rendition, replaying the one whose alignment scores lowest (the
# replay peer's alignment settings, p2a.predictors.base.REPLAY_SETTINGS); with one demonstration
# it is procrustes_replay; a replay ends where its rendition ends. See p2a/bench/peers.py.
_target_: p2a.bench.method.Method
_recursive_: false
name: multi_reference_replay
label: MultiReferenceReplay
model:
  _target_: p2a.predictors.multi_reference_replay.MultiReferenceReplay
