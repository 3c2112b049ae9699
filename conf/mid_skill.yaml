# Mid-skill prompts (p2a.bench.mid_skill): the other demonstrations of LASA's shapes, moved, 35 % prompts that
# start part-way through the skill, prefix-only vs segment alignment.
#   python -m experiments.mid_skill              # the test half
#   python -m experiments.mid_skill half=dev
# Every setting and its default: experiments.mid_skill.MidSkillApp (the schema below).
defaults:
  - mid_skill_schema
  - _self_

hydra:
  run:
    dir: outputs/mid_skill/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
