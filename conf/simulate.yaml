# The paper's simulation study (§IV-A): one demonstration, prompts made from it by
# translation, scaling and rotation, GeoGP against the exact (Cartesian) GP.
#   python -m experiments.simulate
#   python -m experiments.simulate demo.name=heart prompt.fraction=0.4
#   python -m experiments.simulate model@models.geogp=geogp            # the project default
#   python -m experiments.simulate +model@models.geogp_default=geogp   # add a third method
# Every setting and its default: experiments.simulate.SimulateApp (the schema below).
defaults:
  - simulate_schema
  - model@models.geogp: geogp_paper
  - model@models.exact_gp: cartesian_gp
  - kernel: null
  - alignment: null
  - _self_

hydra:
  run:
    dir: outputs/simulate/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/simulate/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
