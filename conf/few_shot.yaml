# python -m experiments.few_shot [half=dev|test|null] ["ks=[1,3]"] [max_prompts=2]
# Every setting and its default: experiments.few_shot.FewShotApp (the schema below).
defaults:
  - few_shot_schema
  - _self_

hydra:
  run:
    dir: outputs/few_shot/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
