# GeoGP with the project's best default (p2a.model.presets.PRESETS["default"], chosen by the core on
# the dev half). Choosing a kernel / alignment group overrides the preset's fields, e.g.
#   python -m experiments.benchmark model=geogp alignment=paper kernel=rbf_trained
# (null fields are dropped, so an unchosen group leaves the preset's value).
_target_: p2a.bench.method.Method
_recursive_: false
name: geogp
label: GeoGP (default)
classify: true
model:
  _target_: p2a.GeoGP
  preset: default
  alignment: ${oc.select:alignment,null}
  kernel: ${oc.select:kernel.kernel,null}
  lengthscale: ${oc.select:kernel.lengthscale,null}
  outputscale: ${oc.select:kernel.outputscale,null}
  noise: ${oc.select:kernel.noise,null}
  train: ${oc.select:kernel.train,null}
