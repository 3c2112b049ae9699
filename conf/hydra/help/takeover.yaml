# `python -m experiments.takeover --help`: the scenarios and every setting the takeover takes
# (the model groups of the benchmark and the typed schemas behind the YAML files are left out).
app_name: takeover

header: |
  python -m experiments.takeover: a simulated Franka Panda takes over a skill from a prompt.

footer: |
  Outputs (metrics.json, takeover.png, config.yaml, takeover.log) go into the run directory,
  outputs/takeover/<date_time> (a sweep, -m: multirun/takeover/<date_time>/<job>);
  summarise a sweep with: python -m experiments.summarise inputs=[multirun/takeover/<date_time>]
  Use --hydra-help to view Hydra's own flags.

template: |
  ${hydra.help.header}
  == Scenarios ==
  Choose one with scenario=<name> (the registered ones, p2a.sim.scenarios):

  ${takeover_scenarios:}

  == Examples ==
    python -m experiments.takeover                        # passive, the treble clef
    python -m experiments.takeover scenario=active        # drag, release, classify, complete
    python -m experiments.takeover scenario=spatial
    python -m experiments.takeover sim.gui=true           # the PyBullet window with live ink
    python -m experiments.takeover video=true             # also write takeover.gif
    python -m experiments.takeover -m scenario=passive,active,spatial   # a sweep
    python -m experiments.takeover scenario=active --help # the active scenario's settings

  == Model ==
  model.preset: a GeoGP preset (default, paper, segments), or +model.<field>=<value> for
  one field of p2a.GeoGP; model.calibration: the tube calibration. The takeover drives
  GeoGP only (the benchmark's other methods are not takeover models).

  == Settings ==
  Every value below can be overridden (scenario.truncate=20, goals.ink_coverage=0.9, ...)
  and is checked before anything is simulated:

  $CONFIG
  ${hydra.help.footer}
