# The fault matrix: seeded takeover runs under faults, each must end in a true outcome.
#   python -m experiments.faults                 # the matrix (full takeover runs, a few minutes)
#   python -m experiments.faults quick=true      # short shapes, a subset (the test)
#   python -m experiments.faults mode=link       # watchdog false alarms, channel only (no physics)
# Writes faults.csv / faults.md (or link.csv / link.md) into the run dir and prints the table.
# Every setting and its default, the matrix's cases too: experiments.faults.FaultsApp (the
# schema below). A case is overridden or added on the command line, e.g.
#   python -m experiments.faults "+cases.loss_60={scenario: passive, set: {channel: {loss: 0.6}}, expect: [held]}"
defaults:
  - faults_schema
  - _self_

hydra:
  run:
    dir: outputs/faults/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
