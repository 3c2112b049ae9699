# python -m experiments.core_checks — the core library's headline numbers (issue 2).
fractions: [0.3, 0.4, 0.5, 0.6]   # self-consistency prefixes
similarity: {scale: 1.7, angle: 0.9, shift: [0.3, -0.2]}
output: core_checks.json
hydra:
  run:
    dir: outputs/core_checks/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
