# The simulated world: every setting and its default is p2a.sim.physics.world_config.WorldConfig
# (the schema selected below; its ranges: p2a.sim.takeover.settings); the impedance gains are
# WorldConfig's GAINS, TaskSpaceImpedance's defaults too. Gains measured on this Panda model:
# rotational damping much above ~2 N·m·s/rad is unstable at 1 kHz.
# Override any setting on the command line (sim.gui=true, sim.controller.backend=numpy) or below.
defaults:
  - panda_schema
  - _self_
