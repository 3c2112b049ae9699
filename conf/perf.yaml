# python -m experiments.perf — speed and memory of the prediction path (issue 6).
defaults:
  - _self_

seed: 0
repeats: 7                 # medians over this many repeats
step:                      # (a) one rollout step, naive GPyTorch call vs the fast path
  demo_length: 200
  calls: 200
latency:                   # (b) classify + complete on a library
  skills: 30
  demo_length: 200
  prompt_length: 100
fit:                       # (c) fit time
  lengths: [200, 1000]
controller:                # (d) one 1 kHz control step vs a bare physics step
  enabled: true
  steps: 500                 # steps per block; control and bare physics blocks alternate
  blocks: 15                 # blocks of each (medians over them)
long:                      # (f) long demos: one exact GP up to exact_up_to, local experts for all
  enabled: true
  lengths: [1000, 2000, 5000, 10000, 20000]
  exact_up_to: 4000
  experts: null              # {size, overlap}; null: what GeoGP() uses above 1500 training windows
library:                   # (g) 26 LASA skills among distractors, grown through these sizes
  enabled: true
  sizes: [30, 100, 300, 1000]
  prompts_per_shape: 2       # other people's half prompts per LASA shape
  ceiling: true              # also the best any shape's demo could do among the distractors
few_shot:                  # (h) skills of several renditions: fit, learn, classify + complete
  enabled: true
  renditions: 3              # K; the library is also timed at K = 1 for the ratio
  shape: Angle               # fit: the first K LASA demos of this shape (other people's)
  demo_length: ${latency.demo_length}
  skills: ${latency.skills}  # the library: (b)'s skills, each learning K - 1 more renditions
  prompt_length: ${latency.prompt_length}
model:                     # GeoGP settings used throughout (GeoGP(): the best preset)
  preset: default
output: perf.json

hydra:
  job:
    chdir: false
