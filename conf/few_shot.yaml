# python -m experiments.few_shot [half=dev|test|null] ["ks=[1,3]"] [max_prompts=2]
model:
  _target_: p2a.GeoGP        # GeoGP(): the project's best settings
peers:                       # compared on the same renditions and prompts (null: none)
  MultiReferenceReplay: {_target_: p2a.predictors.multi_reference_replay.MultiReferenceReplay}
  ProMP: {_target_: p2a.predictors.promp.ProMPPeer}
ks: [1, 2, 3, 5]             # renditions per skill: demos 0 .. K-1 of each single-shape LASA set
half: test                   # dev | test | null (both); settings are chosen on dev
fractions: [0.3, 0.5]        # prompt length, as a fraction of the prompt demo's arc length
jitter: [0.0005]             # std (m) of noise added to the prompt samples
seed: 0
recognition: true            # also open-set recognition per K (the bundled rule and each skill's own)
recognition_fractions: [0.3, 0.5, 0.7, 0.9]
max_shapes: null             # the first that many shapes of the half (quick runs)
max_prompts: null            # cases per (shape, K) (quick runs)
fit_calibration: false       # fit the tube calibrations of K >= 2 on the dev half instead
write_bundled: false         # with fit_calibration: also into p2a/_calibration (a checkout only)
hydra:
  run:
    dir: outputs/few_shot/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
