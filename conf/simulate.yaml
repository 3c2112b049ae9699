# The paper's simulation study (§IV-A): one demonstration, prompts made from it by
# translation, scaling and rotation, GeoGP against the exact (Cartesian) GP.
#   python -m experiments.simulate
#   python -m experiments.simulate demo.name=heart prompt.fraction=0.4
#   python -m experiments.simulate model@models.geogp=geogp            # the project default
#   python -m experiments.simulate +model@models.geogp_default=geogp   # add a third method
defaults:
  - model@models.geogp: geogp_paper
  - model@models.exact_gp: cartesian_gp
  - kernel: null
  - alignment: null
  - _self_

demo:
  source: bundled       # bundled: p2a.datasets.demos.load_demo(name) | lasa: p2a.datasets.lasa shape
  name: alpha
  lasa_demo: 0          # which LASA demonstration, for source=lasa

prompt:
  fraction: 0.5         # prompt length as a fraction of the moved demo
  cut: arclength        # arclength | samples
  noise: 0.0            # std (m) of noise added to the prompt
  seed: 0
  min_prompt: 12

# p -> c + s R(angle) (p - c) + translation, c = the demo's centroid
transforms:
  translation: {scale: 1.0, angle_deg: 0.0, translation: [0.08, -0.05]}
  scaling: {scale: 1.6, angle_deg: 0.0, translation: [0.0, 0.0]}
  rotation: {scale: 1.0, angle_deg: 75.0, translation: [0.0, 0.0]}

dt: 0.05                # sample period (s) for the time axes
threads: 1

hydra:
  run:
    dir: outputs/simulate/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/simulate/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
