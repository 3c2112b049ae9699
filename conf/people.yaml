# Other people at their own pace (p2a.bench.people): Omniglot handwriting, 20 people per character.
#   python -m experiments.people                  # the test half (Early_Aramaic, Sanskrit)
#   python -m experiments.people half=dev         # the dev half (Greek, Japanese_(katakana), Latin)
#   python -m experiments.people sections=[recognition] drawers=[2,5,8]
# Every setting and its default: experiments.people.PeopleApp (the schema below).
defaults:
  - people_schema
  - _self_

hydra:
  help:
    app_name: people
    header: |
      python -m experiments.people (p2a-people): Omniglot handwriting by 20 people per character;
      pace, prediction and recognition against replay, ProMP, $1 and $P (docs/people.md).
  run:
    dir: outputs/people/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
